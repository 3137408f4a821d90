#pragma once
// Safe file output: every writer goes through writeFileAtomically so a crash or a full disk never
// leaves a half-written file, and an existing file is replaced only once the new one is complete.
#include <functional>
#include <ostream>
#include <string>

namespace gs {

// Calls write(out) on a stream to a temporary file in path's folder, then renames it onto path.
// Throws InputError naming the path if the folder is missing or the write or rename fails;
// the temporary file is removed on any failure.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Creates the parent folders of path if they do not exist.
void createParentFolders(const std::string& path);

} // namespace gs
