// The viewer's autosave and crash recovery (viewer/autosave.h).
#include "autosave.h"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "error.h"
#include "file_util.h"

namespace gs::viewer {

namespace {

// The process id in a lock file, or 0 when there is none or it is unreadable.
long lockOwner(const std::string& lock) {
  std::ifstream in(lock);
  long pid = 0;
  if (!(in >> pid) || pid <= 0)
    return 0;
  return pid;
}

bool running(long pid) {
  return pid > 0 && (::kill(pid_t(pid), 0) == 0 || errno == EPERM);
}

} // namespace

std::string defaultAutosavePath() {
  std::filesystem::path folder;
  if (const char* state = std::getenv("XDG_STATE_HOME"); state && *state)
    folder = state;
  else if (const char* home = std::getenv("HOME"); home && *home)
    folder = std::filesystem::path(home) / ".local" / "state";
  else
    return {};
  return (folder / "garmentsketch" / "autosave.json").string();
}

Autosave::Autosave(std::string path) : path_(std::move(path)), lock_(path_ + ".lock") {
  std::error_code error;
  std::filesystem::path file(path_);
  if (file.has_parent_path())
    std::filesystem::create_directories(file.parent_path(), error);
  if (error) {
    note_ = "autosave off: cannot create " + file.parent_path().string() + ": " + error.message();
    return;
  }
  long owner = lockOwner(lock_);
  if (owner != 0 && owner != long(::getpid()) && running(owner)) {
    note_ = "autosave off: another viewer (process " + std::to_string(owner) + ") autosaves to " +
            path_;
    return;
  }
  if (std::filesystem::exists(lock_) && std::filesystem::exists(path_)) {
    // The lock outlived its process: that session crashed. Keep its strokes out of reach of
    // this session's autosaves.
    std::filesystem::path recovered = file;
    recovered.replace_extension(".recovered.json");
    std::filesystem::rename(file, recovered, error);
    if (!error) {
      recovered_ = recovered.string();
      note_ = "the last session did not end cleanly; its layers are in " + recovered_ +
              ": Ctrl+R restores them";
    }
  }
  try {
    writeFileAtomically(lock_, [](std::ostream& out) { out << ::getpid() << "\n"; });
  } catch (const std::exception& e) {
    note_ = std::string("autosave off: ") + e.what();
    return;
  }
  enabled_ = true;
}

Autosave::~Autosave() {
  if (enabled_) {
    std::error_code ignored;
    std::filesystem::remove(lock_, ignored);
  }
}

std::string Autosave::save(const std::string& text) {
  if (!enabled_)
    return {};
  try {
    writeFileAtomically(path_, [&](std::ostream& out) { out << text; });
  } catch (const std::exception& e) {
    return std::string("autosave failed: ") + e.what();
  }
  return {};
}

} // namespace gs::viewer
