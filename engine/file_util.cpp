#include "file_util.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

#include <unistd.h>

#include "error.h"

namespace gs {

namespace fs = std::filesystem;

std::string readTextFile(const std::string& path, size_t maxBytes) {
  std::error_code error;
  if (!fs::is_regular_file(path, error))
    throw InputError(path + ": no such file");
  auto size = fs::file_size(path, error);
  if (error)
    throw InputError(path + ": cannot read: " + error.message());
  if (size > maxBytes)
    throw InputError(path + ": " + std::to_string(size) + " bytes; the limit is " +
                     std::to_string(maxBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path + ": cannot open");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad())
    throw InputError(path + ": read failed");
  return text;
}

void createParentFolders(const std::string& path) {
  fs::path parent = fs::path(path).parent_path();
  if (parent.empty())
    return;
  std::error_code error;
  fs::create_directories(parent, error);
  if (error)
    throw InputError(parent.string() + ": cannot create folder: " + error.message());
}

bool sameFile(const std::string& a, const std::string& b) {
  std::error_code error;
  if (fs::exists(a, error) && fs::exists(b, error)) {
    bool same = fs::equivalent(a, b, error);
    return !error && same;
  }
  fs::path ca = fs::weakly_canonical(fs::absolute(a, error), error);
  if (error)
    return false;
  fs::path cb = fs::weakly_canonical(fs::absolute(b, error), error);
  return !error && ca == cb;
}

void checkOutputPaths(const std::vector<std::string>& outputs,
                      const std::vector<std::string>& inputs) {
  for (size_t o = 0; o < outputs.size(); ++o) {
    if (outputs[o].empty())
      continue;
    for (const std::string& input : inputs)
      if (!input.empty() && sameFile(outputs[o], input))
        throw InputError(outputs[o] + ": is the input file " + input +
                         "; refusing to overwrite an input (choose another output path)");
    for (size_t other = 0; other < o; ++other)
      if (!outputs[other].empty() && sameFile(outputs[o], outputs[other]))
        throw InputError(outputs[o] + ": names the same file as the output " + outputs[other] +
                         "; each output needs its own path");
  }
}

std::string lowerExtension(const std::string& path) {
  std::string extension = fs::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return extension;
}

namespace {

// The folder a new file at `path` goes into; throws when path is a folder or that folder is
// missing (see checkOutputFile).
fs::path outputFolder(const std::string& path) {
  fs::path target(path);
  if (fs::is_directory(target))
    throw InputError(path + ": is a folder, not a file");
  fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(folder))
    throw InputError(path + ": folder " + folder.string() + " does not exist");
  return folder;
}

} // namespace

void checkOutputFile(const std::string& path, const std::string& kind,
                     const std::vector<std::string>& extensions) {
  if (fs::is_directory(path))
    throw InputError(path + ": is a folder, not a file");
  const std::string extension = lowerExtension(path);
  if (std::find(extensions.begin(), extensions.end(), extension) == extensions.end()) {
    std::string need;
    for (size_t k = 0; k < extensions.size(); ++k)
      need.append(k == 0 ? "" : k + 1 == extensions.size() ? " or " : ", ").append(extensions[k]);
    throw InputError(path + ": " +
                     (extension.empty()
                          ? "no file extension"
                          : "unsupported " + kind + " extension '" + extension + "'") +
                     " (need " + need + " for the " + kind + " file)");
  }
  outputFolder(path);
}

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  fs::path target(path);
  const fs::path folder = outputFolder(path);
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
