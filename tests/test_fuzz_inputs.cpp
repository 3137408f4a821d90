// Replays the inputs in tests/data/fuzz/<reader>/ through their readers: each is a file that
// once crashed, hung or exhausted memory in a reader (found by the fuzz targets in tests/fuzz or
// by a targeted probe, see docs/reliability.md), and must now be refused with exactly the
// InputError its sidecar `<file>.expect` gives ("<path>: " + the sidecar's line).
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "body_io.h"
#include "design.h"
#include "error.h"
#include "sketch.h"

namespace {

namespace fs = std::filesystem;

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The reader's message for the file, or "(loaded)".
std::string messageFor(const std::string& reader, const std::string& path) {
  try {
    if (reader == "gltf" || reader == "obj")
      gs::loadBody(path);
    else if (reader == "sketch")
      gs::readSketch(path);
    else if (reader == "design")
      gs::readDesign(path);
    else
      return "(unknown reader folder)";
  } catch (const gs::InputError& error) {
    return error.what();
  }
  return "(loaded)";
}

} // namespace

TEST_CASE("fuzz regression inputs are refused with their expected message", "[fuzz]") {
  fs::path root = fs::path(GS_SOURCE_DIR) / "tests" / "data" / "fuzz";
  REQUIRE(fs::is_directory(root));
  size_t replayed = 0;
  for (const auto& folder : fs::directory_iterator(root)) {
    if (!folder.is_directory())
      continue;
    std::string reader = folder.path().filename().string();
    for (const auto& entry : fs::directory_iterator(folder.path())) {
      fs::path input = entry.path();
      if (input.extension() == ".expect")
        continue;
      fs::path expectFile = input;
      expectFile += ".expect";
      std::string expected = readText(expectFile);
      while (!expected.empty() && (expected.back() == '\n' || expected.back() == '\r'))
        expected.pop_back();
      CAPTURE(input.string());
      REQUIRE_FALSE(expected.empty()); // every input has its sidecar
      CHECK(messageFor(reader, input.string()) == input.string() + ": " + expected);
      ++replayed;
    }
  }
  CHECK(replayed >= 2);
}
