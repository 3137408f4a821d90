#include "file_util.h"

#include <filesystem>
#include <fstream>
#include <system_error>

#include <unistd.h>

#include "error.h"

namespace gs {

namespace fs = std::filesystem;

void createParentFolders(const std::string& path) {
  fs::path parent = fs::path(path).parent_path();
  if (parent.empty())
    return;
  std::error_code error;
  fs::create_directories(parent, error);
  if (error)
    throw InputError(parent.string() + ": cannot create folder: " + error.message());
}

void writeFileAtomically(const std::string& path,
                         const std::function<void(std::ostream&)>& write) {
  fs::path target(path);
  if (fs::is_directory(target))
    throw InputError(path + ": is a folder, not a file");
  fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(folder))
    throw InputError(path + ": folder " + folder.string() + " does not exist");
  // Built with append: GCC 12 warns falsely (-Wrestrict) on a chain of string operator+.
  std::string tempName(".");
  tempName.append(target.filename().string()).append(".tmp").append(std::to_string(::getpid()));
  fs::path temp = folder / tempName;
  try {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw InputError(path + ": cannot create a file in " + folder.string());
    write(out);
    out.flush();
    if (!out)
      throw InputError(path + ": write failed (disk full?)");
    out.close();
    std::error_code error;
    fs::rename(temp, target, error);
    if (error)
      throw InputError(path + ": cannot move the finished file into place: " + error.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
}

} // namespace gs
