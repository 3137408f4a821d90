#pragma once
// Crash recovery for the viewer (docs/viewer.md, "Autosave"). After every edit the whole session
// (every layer) is written, atomically, to an autosave file: the inline session file of
// viewer/session_file.h. While a viewer runs
// it holds PATH.lock, which names its process; a clean exit removes the lock. A viewer that
// starts and finds a lock whose process is gone knows that session crashed: it moves that
// session's file aside to PATH's ".recovered.json" sibling (so its own autosaves cannot
// overwrite it) and offers it back (Ctrl+R, or --restore).
#include <optional>
#include <string>

namespace gs::viewer {

// $XDG_STATE_HOME/garmentsketch/autosave.json, or ~/.local/state/garmentsketch/autosave.json;
// empty when neither variable is set.
std::string defaultAutosavePath();

class Autosave {
public:
  // Takes the lock for `path`, creating its folder. When another running viewer holds it, this
  // one does not autosave (enabled() is false, note() says why).
  explicit Autosave(std::string path);
  ~Autosave(); // a clean exit: the lock goes, the file stays
  Autosave(const Autosave&) = delete;
  Autosave& operator=(const Autosave&) = delete;

  bool enabled() const { return enabled_; }
  const std::string& path() const { return path_; }
  // One line for the user about what happened at start (a crash recovered, autosave off), or
  // empty.
  const std::string& note() const { return note_; }
  // The crashed session's file, moved aside at start, or empty.
  const std::string& recoveredPath() const { return recovered_; }

  // Writes `text` (the inline session file) atomically; no-op when disabled. Returns an error
  // message, or empty.
  std::string save(const std::string& text);

private:
  std::string path_, lock_, recovered_, note_;
  bool enabled_ = false;
};

} // namespace gs::viewer
