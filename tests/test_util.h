#pragma once
// Helpers shared by the tests: the optional shared test bodies and small analytic meshes.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "mesh.h"

namespace gs::test {

// The bodies in ../shared/bodies (absolute paths), or empty when that folder is absent, in which
// case tests that need them report a skip and pass.
inline std::vector<std::string> sharedBodies() {
  std::vector<std::string> paths;
  std::error_code error;
  if (!std::filesystem::is_directory(GS_SHARED_BODIES, error))
    return paths;
  for (const auto& entry : std::filesystem::directory_iterator(GS_SHARED_BODIES, error))
    if (entry.path().extension() == ".glb")
      paths.push_back(entry.path().string());
  std::sort(paths.begin(), paths.end());
  return paths;
}

// A temporary folder for a test's files, removed when the object goes.
struct TempFolder {
  std::filesystem::path path;
  TempFolder() {
    path = std::filesystem::temp_directory_path() /
           ("garmentsketch-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
    std::filesystem::create_directories(path);
  }
  ~TempFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
  static int& counter() {
    static int n = 0;
    return n;
  }
};

} // namespace gs::test
