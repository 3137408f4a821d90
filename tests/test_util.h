#pragma once
// Helpers shared by the tests: the optional shared test bodies and small analytic meshes.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <glm/geometric.hpp>

#include "corners.h"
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

// Volume enclosed by a closed mesh (positive when it is counter-clockwise seen from outside).
inline double signedVolume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    glm::dvec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
               c = mesh.positions[mesh.indices[3 * t + 2]];
    volume += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  return volume;
}

// Straight runs between the given points, sampled every 3 mm (a pen's density).
inline Polyline2 pen(const Polyline2& corners) {
  Polyline2 out{corners.front()};
  for (size_t i = 1; i < corners.size(); ++i) {
    glm::vec2 a = corners[i - 1], b = corners[i];
    int n = std::max(1, int(std::ceil(glm::distance(a, b) / 0.003f)));
    for (int k = 1; k <= n; ++k)
      out.push_back(glm::mix(a, b, float(k) / float(n)));
  }
  return out;
}

} // namespace gs::test
