#pragma once
// Shared by the libFuzzer targets: the engine reports every bad input as gs::InputError, so a
// target catches exactly that and lets anything else (another exception, a sanitizer report,
// a crash) reach libFuzzer as a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "body_io.h"
#include "error.h"

namespace gs::fuzz {

// A private folder for this fuzzing process (in /dev/shm when it exists, so writing the input
// to a file costs no disk I/O). The loaders that take a path read the input from there.
inline const std::filesystem::path& scratchFolder() {
  static const std::filesystem::path folder = [] {
    std::filesystem::path base = std::filesystem::is_directory("/dev/shm")
                                     ? "/dev/shm"
                                     : std::filesystem::temp_directory_path();
    std::filesystem::path f = base / ("garmentsketch-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(f);
    return f;
  }();
  return folder;
}

// Writes the input to scratchFolder()/name and returns the path.
inline std::string writeInput(const uint8_t* data, size_t size, const std::string& name) {
  std::string path = (scratchFolder() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

// Loads the body file at `path`: a bad file must be an InputError, and a loaded body must have
// whole triangles whose indices are all in range; anything else aborts (a finding).
inline void checkBodyFile(const std::string& path) {
  try {
    Body body = loadBody(path);
    if (body.mesh.indices.empty() || body.mesh.indices.size() % 3 != 0)
      std::abort();
    for (uint32_t index : body.mesh.indices)
      if (index >= body.mesh.positions.size())
        std::abort();
  } catch (const InputError&) {
  }
}

} // namespace gs::fuzz
