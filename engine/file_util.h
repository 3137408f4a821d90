#pragma once
// Safe file output: every writer goes through writeFileAtomically so a crash or a full disk never
// leaves a half-written file, and an existing file is replaced only once the new one is complete.
#include <cstddef>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace gs {

// Calls write(out) on a stream to a temporary file in path's folder, then renames it onto path.
// Throws InputError naming the path if the folder is missing or the write or rename fails;
// the temporary file is removed on any failure.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// The whole file as text. Throws InputError "<path>: no such file", "<path>: N bytes; the limit
// is M", "<path>: cannot open" or "<path>: read failed".
std::string readTextFile(const std::string& path, size_t maxBytes);

// Creates the parent folders of path if they do not exist.
void createParentFolders(const std::string& path);

// True when a and b name the same file: the same inode when both exist (so a hard or symbolic
// link to an input counts), else the same absolute path once `.`, `..` and links in the
// existing part are resolved.
bool sameFile(const std::string& a, const std::string& b);

// Checks a command's output paths before any work starts, so an input is never overwritten and
// no output is written twice. Empty strings are skipped. Throws InputError
// "<output>: is the input file <input>; refusing to overwrite an input (choose another output
// path)" or "<output>: names the same file as the output <other>; each output needs its own
// path".
void checkOutputPaths(const std::vector<std::string>& outputs,
                      const std::vector<std::string>& inputs);

// The extension of path's file name in lower case, with its dot ("" when it has none).
std::string lowerExtension(const std::string& path);

// Checks before any work that `path` can take a new `kind` file ("glTF", "OBJ", "PNG"): it is not
// a folder, its extension is one of `extensions` (lower case with the dot, matched in any case),
// and its folder exists. Throws InputError "<path>: is a folder, not a file", "<path>: unsupported
// <kind> extension '.x' (need .a or .b for the <kind> file)" (or "no file extension (need ...)")
// or "<path>: folder <folder> does not exist": faults that writeFileAtomically and the savers
// would otherwise meet only after the work.
void checkOutputFile(const std::string& path, const std::string& kind,
                     const std::vector<std::string>& extensions);

} // namespace gs
