// Safe file output (engine/file_util.h): writes land whole or not at all, a failed write keeps the
// old file and leaves no temporary behind, and an output naming an input (directly, through
// `..`, or through a hard or symbolic link) or another output is refused with a clear message.
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "error.h"
#include "file_util.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using gs::test::TempFolder;

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void writePlain(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

size_t entries(const fs::path& folder) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(folder))
    ++n;
  return n;
}

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const gs::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

} // namespace

TEST_CASE("writeFileAtomically writes and replaces whole files", "[file_util]") {
  TempFolder tmp;
  std::string path = tmp.file("out.txt");
  gs::writeFileAtomically(path, [](std::ostream& out) { out << "first"; });
  CHECK(readFile(path) == "first");
  gs::writeFileAtomically(path, [](std::ostream& out) { out << "second, longer"; });
  CHECK(readFile(path) == "second, longer");
  CHECK(entries(tmp.path) == 1); // no temporary file left next to it
}

TEST_CASE("a write that fails half way keeps the old file and leaves no temporary", "[file_util]") {
  TempFolder tmp;
  std::string path = tmp.file("keep.glb");
  writePlain(path, "old contents");
  // The writer fails after writing part of the new file, as a crash or a full disk would.
  auto failing = [](std::ostream& out) {
    out << "half of the new ";
    throw gs::InputError("simulated failure");
  };
  CHECK_THROWS_WITH(gs::writeFileAtomically(path, failing), "simulated failure");
  CHECK(readFile(path) == "old contents");
  CHECK(entries(tmp.path) == 1);
  // A new file that fails is never created at all.
  std::string fresh = tmp.file("fresh.glb");
  CHECK_THROWS_AS(gs::writeFileAtomically(fresh, failing), gs::InputError);
  CHECK_FALSE(fs::exists(fresh));
  CHECK(entries(tmp.path) == 1);
  // Other exceptions (std::bad_alloc, ...) clean up the same way.
  auto throwsOther = [](std::ostream& out) {
    out << "x";
    throw std::runtime_error("other");
  };
  CHECK_THROWS_AS(gs::writeFileAtomically(fresh, throwsOther), std::runtime_error);
  CHECK(entries(tmp.path) == 1);
}

TEST_CASE("writeFileAtomically names a missing folder and a folder as target", "[file_util]") {
  TempFolder tmp;
  std::string missing = tmp.file("no/such/folder/out.obj");
  CHECK_THAT(messageOf([&] { gs::writeFileAtomically(missing, [](std::ostream&) {}); }),
             Catch::Contains("out.obj: folder") && Catch::Contains("does not exist"));
  CHECK_THAT(messageOf([&] { gs::writeFileAtomically(tmp.path.string(), [](std::ostream&) {}); }),
             Catch::Contains("is a folder, not a file"));
}

TEST_CASE("checkOutputFile refuses a path the savers cannot take, before any work", "[file_util]") {
  TempFolder tmp;
  const std::vector<std::string> gltf = {".glb", ".gltf"};
  CHECK_NOTHROW(gs::checkOutputFile(tmp.file("out.glb"), "glTF", gltf));
  CHECK_NOTHROW(gs::checkOutputFile(tmp.file("OUT.GLTF"), "glTF", gltf)); // any case
  CHECK_THAT(messageOf([&] { gs::checkOutputFile(tmp.file("out.md"), "glTF", gltf); }),
             Catch::Contains("out.md: unsupported glTF extension '.md' (need .glb or .gltf for "
                             "the glTF file)"));
  CHECK_THAT(messageOf([&] { gs::checkOutputFile(tmp.file("out"), "glTF", gltf); }),
             Catch::Contains("out: no file extension (need .glb or .gltf for the glTF file)"));
  CHECK_THAT(messageOf([&] {
               gs::checkOutputFile(tmp.file("a.png"), "PNG", {".png", ".apng", ".mng"});
               gs::checkOutputFile(tmp.file("a.jpg"), "PNG", {".png", ".apng", ".mng"});
             }),
             Catch::Contains("(need .png, .apng or .mng for the PNG file)"));
  CHECK_THAT(messageOf([&] { gs::checkOutputFile(tmp.file("no/such/out.glb"), "glTF", gltf); }),
             Catch::Contains("out.glb: folder") && Catch::Contains("does not exist"));
  fs::create_directories(tmp.path / "folder.glb");
  CHECK_THAT(messageOf([&] { gs::checkOutputFile(tmp.file("folder.glb"), "glTF", gltf); }),
             Catch::Contains("folder.glb: is a folder, not a file"));
}

TEST_CASE("sameFile sees through dots, links and missing files", "[file_util]") {
  TempFolder tmp;
  fs::create_directories(tmp.path / "sub");
  std::string a = tmp.file("a.json");
  writePlain(a, "{}");
  CHECK(gs::sameFile(a, a));
  CHECK(gs::sameFile(a, tmp.file("sub/../a.json")));
  CHECK(gs::sameFile(a, tmp.file("./a.json")));
  fs::create_hard_link(a, tmp.path / "hard.json");
  CHECK(gs::sameFile(a, tmp.file("hard.json")));
  fs::create_symlink(a, tmp.path / "soft.json");
  CHECK(gs::sameFile(tmp.file("soft.json"), a));
  writePlain(tmp.file("b.json"), "{}");
  CHECK_FALSE(gs::sameFile(a, tmp.file("b.json")));
  // Neither exists yet: equal paths are the same file, different ones are not.
  CHECK(gs::sameFile(tmp.file("new.glb"), tmp.file("sub/../new.glb")));
  CHECK_FALSE(gs::sameFile(tmp.file("new.glb"), tmp.file("new.obj")));
}

TEST_CASE("checkOutputPaths refuses overwriting an input and writing one file twice",
          "[file_util]") {
  TempFolder tmp;
  std::string sketch = tmp.file("sketch.json");
  writePlain(sketch, "{}");
  fs::create_symlink(sketch, tmp.path / "link.json");
  CHECK_NOTHROW(gs::checkOutputPaths({tmp.file("g.glb"), tmp.file("g.obj"), ""}, {sketch, ""}));
  CHECK(messageOf([&] { gs::checkOutputPaths({sketch}, {sketch}); }) ==
        sketch + ": is the input file " + sketch +
            "; refusing to overwrite an input (choose another output path)");
  CHECK_THAT(messageOf([&] { gs::checkOutputPaths({tmp.file("link.json")}, {sketch}); }),
             Catch::Contains("refusing to overwrite an input"));
  CHECK_THAT(messageOf([&] {
               gs::checkOutputPaths({tmp.file("g.glb"), tmp.file("./g.glb")}, {});
             }),
             Catch::Contains("./g.glb: names the same file as the output") &&
                 Catch::Contains("each output needs its own path"));
  CHECK(readFile(sketch) == "{}");
}
