// Body and garment file I/O: the shared test bodies against the facts in SOURCES.md, save/load
// round trips, the glTF features the loader must handle (hierarchy, strips, mirroring, skins),
// and every fault a loader reports, each with the words of its message.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include <catch2/catch.hpp>

#include "body_io.h"
#include "error.h"
#include "test_util.h"

namespace {

using gs::test::TempFolder;

void writeFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

template <typename T>
std::string bytesOf(const std::vector<T>& values) {
  std::string bytes(values.size() * sizeof(T), '\0');
  if (!values.empty())
    std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

std::string base64(const std::string& bytes) {
  const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size())
      v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size())
      v |= uint32_t(uint8_t(bytes[i + 2]));
    out += digits[v >> 18 & 63];
    out += digits[v >> 12 & 63];
    out += i + 1 < bytes.size() ? digits[v >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? digits[v & 63] : '=';
  }
  return out;
}

std::string dataUri(const std::string& bytes) {
  return "data:application/octet-stream;base64," + base64(bytes);
}

// A small .gltf with one mesh 'tri' whose fields a test can spoil one at a time. The buffer holds
// the positions (bufferView 0, accessor 0) and then the indices (bufferView 1, accessor 1).
struct TestGltf {
  std::vector<float> positions{0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::vector<uint32_t> indices{0, 1, 2};
  bool indexed = true;
  int mode = 4;
  long long positionCount = -1; // accessor 0 count; -1: positions.size() / 3
  int positionComponentType = 5126;
  int indexComponentType = 5125;
  long long positionViewLength = -1; // bufferView 0 byteLength; -1: the positions' bytes
  std::string uri;                   // empty: a data URI of the buffer
  std::string nodes = R"([{"mesh":0}])";
  std::string sceneNodes = "[0]";
  std::string extra; // more top-level members, starting with a comma

  std::string buffer() const { return bytesOf(positions) + (indexed ? bytesOf(indices) : ""); }

  std::string text() const {
    size_t positionBytes = positions.size() * 4;
    size_t indexBytes = indices.size() * 4;
    std::string count =
        std::to_string(positionCount >= 0 ? size_t(positionCount) : positions.size() / 3);
    std::string viewLength =
        std::to_string(positionViewLength >= 0 ? size_t(positionViewLength) : positionBytes);
    std::string primitive = R"({"attributes":{"POSITION":0})" +
                            std::string(indexed ? R"(,"indices":1)" : "") +
                            ",\"mode\":" + std::to_string(mode) + "}";
    std::string accessors = R"([{"bufferView":0,"componentType":)" +
                            std::to_string(positionComponentType) + R"(,"count":)" + count +
                            R"(,"type":"VEC3"})";
    std::string views = R"([{"buffer":0,"byteLength":)" + viewLength + "}";
    if (indexed) {
      accessors += R"(,{"bufferView":1,"componentType":)" + std::to_string(indexComponentType) +
                   R"(,"count":)" + std::to_string(indices.size()) + R"(,"type":"SCALAR"})";
      views += R"(,{"buffer":0,"byteOffset":)" + std::to_string(positionBytes) +
               R"(,"byteLength":)" + std::to_string(indexBytes) + "}";
    }
    accessors += "]";
    views += "]";
    std::string bytes = buffer();
    return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":)" + sceneNodes +
           R"(}],"nodes":)" + nodes + R"(,"meshes":[{"name":"tri","primitives":[)" + primitive +
           R"(]}],"accessors":)" + accessors + R"(,"bufferViews":)" + views +
           R"(,"buffers":[{"byteLength":)" + std::to_string(bytes.size()) + R"(,"uri":")" +
           (uri.empty() ? dataUri(bytes) : uri) + "\"}]" + extra + "}";
  }
};

// The message of the InputError that loading `path` throws, or "" if it loads.
std::string loadError(const std::string& path) {
  try {
    gs::loadBody(path);
  } catch (const gs::InputError& error) {
    return error.what();
  }
  return "";
}

std::string gltfError(const TempFolder& folder, const TestGltf& gltf,
                      const std::string& name = "body.gltf") {
  writeFile(folder.file(name), gltf.text());
  return loadError(folder.file(name));
}

// Every fault message is one line that starts with the file's path.
void checkMessage(const std::string& message, const std::string& path, const std::string& words) {
  CAPTURE(message);
  CHECK(message.rfind(path + ": ", 0) == 0);
  CHECK(message.find('\n') == std::string::npos);
  CHECK(message.find(words) != std::string::npos);
}

glm::vec3 triangleNormal(const gs::TriangleMesh& mesh, size_t t) {
  glm::vec3 a = mesh.positions[mesh.indices[3 * t]];
  glm::vec3 b = mesh.positions[mesh.indices[3 * t + 1]];
  glm::vec3 c = mesh.positions[mesh.indices[3 * t + 2]];
  glm::vec3 u = b - a, v = c - a;
  return {u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
}

// A unit cube's 8 corners and 12 outward triangles, with per-corner normals and uvs.
gs::ExportMesh cubeMesh(const std::string& name, glm::vec3 offset) {
  gs::ExportMesh mesh;
  mesh.name = name;
  for (int i = 0; i < 8; ++i) {
    glm::vec3 p(float(i & 1), float(i >> 1 & 1), float(i >> 2 & 1));
    mesh.positions.push_back(p + offset);
    mesh.normals.push_back(p * 2.0f - 1.0f); // not unit length: the writer normalises
    mesh.uvs.push_back({p.x, p.y});
  }
  mesh.indices = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                  2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  return mesh;
}

} // namespace

TEST_CASE("shared bodies match SOURCES.md", "[body_io]") {
  std::vector<std::string> bodies = gs::test::sharedBodies();
  if (bodies.empty()) {
    WARN("shared bodies folder " GS_SHARED_BODIES " is absent: skipped");
    return;
  }
  struct Facts {
    size_t triangles;
    glm::vec3 min, max;
    size_t joints;
  };
  // Bounds are given to 1 mm in SOURCES.md.
  const std::map<std::string, Facts> facts = {
      {"makehuman_male_tpose", {26756, {-0.903f, 0.0f, -0.100f}, {0.903f, 1.730f, 0.211f}, 104}},
      {"makehuman_female_tpose", {26756, {-0.759f, 0.0f, -0.091f}, {0.759f, 1.590f, 0.200f}, 104}},
      {"makehuman_female_apose", {26756, {-0.485f, 0.0f, -0.091f}, {0.485f, 1.590f, 0.292f}, 104}},
      {"kenney_platformer_character", {550, {-0.600f, 0.0f, -0.324f}, {0.600f, 1.100f, 0.311f}, 0}},
  };
  for (const std::string& path : bodies) {
    CAPTURE(path);
    gs::Body body = gs::loadBody(path);
    auto found = facts.find(body.name);
    if (found == facts.end()) {
      WARN("no facts for " << path);
      continue;
    }
    const Facts& expected = found->second;
    CHECK(body.mesh.triangleCount() == expected.triangles);
    gs::Bounds bounds = gs::computeBounds(body.mesh);
    for (int axis = 0; axis < 3; ++axis) {
      CAPTURE(axis);
      CHECK(bounds.min[axis] == Approx(expected.min[axis]).margin(0.0006));
      CHECK(bounds.max[axis] == Approx(expected.max[axis]).margin(0.0006));
    }
    // Saved again (positions and joints) and reloaded: same triangles, same positions.
    TempFolder folder;
    gs::ExportScene scene;
    scene.meshes.push_back({body.name, body.mesh.positions, {}, {}, body.mesh.indices});
    scene.joints = body.joints;
    gs::saveGltf(scene, folder.file("again.glb"));
    gs::Body again = gs::loadBody(folder.file("again.glb"));
    CHECK(again.mesh.triangleCount() == body.mesh.triangleCount());
    CHECK(again.mesh.positions == body.mesh.positions);
    REQUIRE(body.joints.size() == expected.joints);
    if (expected.joints > 0) {
      // Skin order from SOURCES.md: root first, head last; root is the only root joint.
      CHECK(body.joints.front().name == "root");
      CHECK(body.joints.back().name == "head");
      size_t roots = 0;
      for (const gs::Joint& joint : body.joints) {
        CHECK(joint.parent < int(body.joints.size()));
        roots += joint.parent < 0;
      }
      CHECK(roots == 1);
      // Joints sit inside the body's bounds; the head above the pelvis.
      int head = body.findJoint("head"), root = body.findJoint("root");
      REQUIRE(head >= 0);
      CHECK(body.joints[size_t(head)].position.y > body.joints[size_t(root)].position.y + 0.4f);
      for (const gs::Joint& joint : body.joints) {
        CAPTURE(joint.name);
        CHECK(joint.position.y >= bounds.min.y - 0.01f);
        CHECK(joint.position.y <= bounds.max.y + 0.01f);
      }
      int upperArm = body.findJoint("upperarm01.L");
      REQUIRE(upperArm >= 0);
      CHECK(body.joints[size_t(upperArm)].parent >= 0);
    }
  }
}

TEST_CASE("save and load round trip glb, gltf and obj", "[body_io]") {
  TempFolder folder;
  gs::ExportScene scene;
  scene.meshes.push_back(cubeMesh("cube a", {0.0f, 0.0f, 0.0f}));
  scene.meshes.push_back(cubeMesh("cube_b", {2.0f, 0.5f, -1.25f}));
  scene.meshes[1].uvs.clear(); // one mesh without uvs: the OBJ vt numbering must still line up
  scene.meshes[1].doubleSided = true;
  scene.joints = {{"hips", {0.0f, 1.0f, 0.0f}, -1},
                  {"spine", {0.0f, 1.3f, 0.05f}, 0},
                  {"leg", {0.1f, 0.5f, 0.0f}, 0}};
  for (const char* name : {"scene.glb", "scene.gltf", "scene.obj", "SCENE.GLB"}) {
    std::string path = folder.file(name);
    CAPTURE(path);
    std::string extension = std::filesystem::path(path).extension().string();
    if (extension == ".obj")
      gs::saveObj(scene, path);
    else
      gs::saveGltf(scene, path);
    gs::Body body = gs::loadBody(path);
    CHECK(body.name == std::filesystem::path(path).stem().string());
    // The meshes are merged in order; written floats read back bit for bit.
    REQUIRE(body.mesh.triangleCount() == 24);
    REQUIRE(body.mesh.positions.size() == 16);
    for (size_t m = 0; m < 2; ++m)
      for (size_t v = 0; v < 8; ++v) {
        CAPTURE(m, v);
        CHECK(body.mesh.positions[8 * m + v] == scene.meshes[m].positions[v]);
      }
    for (size_t i = 0; i < 36; ++i)
      CHECK(body.mesh.indices[36 + i] == 8 + scene.meshes[1].indices[i]);
    CHECK(body.joints.empty()); // joints are saved as plain nodes, without a skin
  }
  // No leftover temporary files from the atomic writes.
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder.path)) {
    CHECK(entry.path().filename().string()[0] != '.');
    ++files;
  }
  CHECK(files == 4);
}

TEST_CASE("saved glTF holds what the validator needs", "[body_io]") {
  // The Khronos validator itself runs outside the tests (see docs/formats-bodies.md); this checks
  // the container: header length, 4-byte aligned padded chunks, and the JSON members.
  TempFolder folder;
  gs::ExportScene scene;
  scene.meshes.push_back(cubeMesh("cube", {0.0f, 0.0f, 0.0f}));
  scene.meshes[0].name = "odd name \"quoted\"";
  scene.joints = {{"root", {0.0f, 0.0f, 0.0f}, -1}, {"tip", {0.0f, 1.0f, 0.0f}, 0}};
  std::string path = folder.file("cube.glb");
  gs::saveGltf(scene, path);
  std::string bytes = readFile(path);
  REQUIRE(bytes.size() >= 28);
  uint32_t header[5];
  std::memcpy(header, bytes.data(), sizeof header);
  CHECK(header[0] == 0x46546C67);
  CHECK(header[1] == 2);
  CHECK(header[2] == bytes.size());
  CHECK(header[3] % 4 == 0);
  CHECK(header[4] == 0x4E4F534A);
  CHECK(bytes.size() % 4 == 0);
  std::string json = bytes.substr(20, header[3]);
  for (const char* member :
       {"\"generator\":\"garmentsketch\"", "\"min\":", "\"max\":", "\"NORMAL\"", "\"TEXCOORD_0\"",
        "\"baseColorFactor\"", "\"metallicFactor\"", "\"roughnessFactor\"", "\"doubleSided\"",
        "\"name\":\"tip\"", "\"componentType\":5125"})
    CHECK(json.find(member) != std::string::npos);

  // Bad export input is refused before anything is written.
  gs::ExportScene bad = scene;
  bad.meshes[0].indices[4] = 8;
  std::string badPath = folder.file("bad.glb");
  CHECK_THROWS_WITH(gs::saveGltf(bad, badPath),
                    Catch::Contains("index 8 is past the vertex count 8"));
  CHECK_THROWS_WITH(gs::saveObj(bad, folder.file("bad.obj")), Catch::Contains("index 8"));
  bad = scene;
  bad.joints[0].parent = 1;
  CHECK_THROWS_WITH(gs::saveGltf(bad, badPath), Catch::Contains("cycle"));
  CHECK(!std::filesystem::exists(badPath));
}

TEST_CASE("saved OBJ uses the slash form of the data present", "[body_io]") {
  TempFolder folder;
  gs::ExportScene scene;
  scene.meshes.push_back(cubeMesh("a", {}));
  scene.meshes.push_back(cubeMesh("b", {}));
  scene.meshes.push_back(cubeMesh("c", {}));
  scene.meshes[1].uvs.clear();
  scene.meshes[2].uvs.clear();
  scene.meshes[2].normals.clear();
  gs::saveObj(scene, folder.file("forms.obj"));
  std::string text = readFile(folder.file("forms.obj"));
  CHECK(text.find("o a\n") != std::string::npos);
  CHECK(text.find("f 1/1/1 3/3/3 2/2/2\n") != std::string::npos);  // v/vt/vn
  CHECK(text.find("f 9//9 11//11 10//10\n") != std::string::npos); // v//vn
  CHECK(text.find("f 17 19 18\n") != std::string::npos);           // v
  CHECK(text.find("vn 0.57735026 0.57735026 0.57735026") != std::string::npos);
}

TEST_CASE("glTF node hierarchy, strips, fans, mirroring and non-indexed primitives", "[body_io]") {
  TempFolder folder;
  SECTION("parent translation then child rotation and scale") {
    // Child rotated 90 degrees about +Z and scaled 2, under a parent moved by (10, 0, 0):
    // local (1, 0, 0) -> (0, 2, 0) -> (10, 2, 0).
    TestGltf gltf;
    gltf.nodes = R"([{"translation":[10,0,0],"children":[1]},
                     {"mesh":0,"rotation":[0,0,0.70710678,0.70710678],"scale":[2,2,2]}])";
    writeFile(folder.file("h.gltf"), gltf.text());
    gs::Body body = gs::loadGltf(folder.file("h.gltf"));
    REQUIRE(body.mesh.positions.size() == 3);
    CHECK(body.mesh.positions[1].x == Approx(10.0f).margin(1e-5));
    CHECK(body.mesh.positions[1].y == Approx(2.0f).margin(1e-5));
    CHECK(body.joints.empty()); // nodes but no skin
    CHECK(body.name == "h");
  }
  SECTION("a matrix node") {
    TestGltf gltf;
    gltf.nodes = R"([{"mesh":0,"matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 5,6,7,1]}])";
    writeFile(folder.file("m.gltf"), gltf.text());
    gs::Body body = gs::loadGltf(folder.file("m.gltf"));
    CHECK(body.mesh.positions[0] == glm::vec3(5, 6, 7));
  }
  SECTION("a mirroring transform keeps the triangle facing outward") {
    // Triangle in the z = 0 plane facing +Z; mirrored in x it must still face +Z.
    TestGltf gltf;
    gltf.nodes = R"([{"mesh":0,"scale":[-1,1,1]}])";
    writeFile(folder.file("mirror.gltf"), gltf.text());
    gs::Body body = gs::loadGltf(folder.file("mirror.gltf"));
    CHECK(body.mesh.positions[1].x == -1.0f);
    CHECK(triangleNormal(body.mesh, 0).z > 0.0f);
  }
  SECTION("a strip of 4 corners is 2 triangles, both facing +Z") {
    TestGltf gltf;
    gltf.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    gltf.indices = {0, 1, 2, 3};
    gltf.mode = 5;
    writeFile(folder.file("strip.gltf"), gltf.text());
    gs::Body body = gs::loadGltf(folder.file("strip.gltf"));
    REQUIRE(body.mesh.triangleCount() == 2);
    CHECK(triangleNormal(body.mesh, 0).z > 0.0f);
    CHECK(triangleNormal(body.mesh, 1).z > 0.0f);
  }
  SECTION("a fan of 5 corners is 3 triangles") {
    TestGltf gltf;
    gltf.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, -1, 1, 0};
    gltf.indices = {0, 1, 2, 3, 4};
    gltf.mode = 6;
    writeFile(folder.file("fan.gltf"), gltf.text());
    gs::Body body = gs::loadGltf(folder.file("fan.gltf"));
    REQUIRE(body.mesh.triangleCount() == 3);
    for (size_t t = 0; t < 3; ++t)
      CHECK(triangleNormal(body.mesh, t).z > 0.0f);
  }
  SECTION("non-indexed triangles get sequential indices; points are skipped") {
    TestGltf gltf;
    gltf.indexed = false;
    gltf.extra = "";
    std::string text = gltf.text();
    // A second primitive of mode POINTS in the same mesh contributes nothing.
    std::string primitive = R"({"attributes":{"POSITION":0},"mode":4})";
    text.replace(text.find(primitive), primitive.size(),
                 primitive + R"(,{"attributes":{"POSITION":0},"mode":0})");
    writeFile(folder.file("plain.gltf"), text);
    gs::Body body = gs::loadGltf(folder.file("plain.gltf"));
    CHECK(body.mesh.indices == std::vector<uint32_t>{0, 1, 2});
  }
  SECTION("sparse positions over an accessor without a bufferView") {
    // Three zero vertices; the sparse part sets vertex 1 to (1, 0, 0) and vertex 2 to (0, 1, 0).
    std::vector<uint32_t> indices{0, 1, 2};
    std::vector<uint8_t> sparseIndices{1, 2, 0, 0}; // 2 used, padded to 4 bytes
    std::vector<float> sparseValues{1, 0, 0, 0, 1, 0};
    std::string buffer = bytesOf(indices) + bytesOf(sparseIndices) + bytesOf(sparseValues);
    std::string accessor = R"({"componentType":5126,"count":3,"type":"VEC3","sparse":{"count":2,
        "indices":{"bufferView":1,"componentType":5121},"values":{"bufferView":2}}})";
    auto text = [&](const std::string& positions) {
      return R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],
      "nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
      "accessors":[)" +
             positions + R"(,{"bufferView":0,"componentType":5125,"count":3,"type":"SCALAR"}],
      "bufferViews":[{"buffer":0,"byteLength":12},{"buffer":0,"byteOffset":12,"byteLength":4},
        {"buffer":0,"byteOffset":16,"byteLength":24}],
      "buffers":[{"byteLength":40,"uri":")" +
             dataUri(buffer) + R"("}]})";
    };
    writeFile(folder.file("sparse.gltf"), text(accessor));
    gs::Body body = gs::loadGltf(folder.file("sparse.gltf"));
    REQUIRE(body.mesh.positions.size() == 3);
    CHECK(body.mesh.positions[0] == glm::vec3(0, 0, 0));
    CHECK(body.mesh.positions[1] == glm::vec3(1, 0, 0));
    CHECK(body.mesh.positions[2] == glm::vec3(0, 1, 0));
    // A sparse index past the count is a fault, not a write out of bounds.
    accessor.replace(accessor.find("\"count\":3"), 9, "\"count\":2");
    writeFile(folder.file("sparse.gltf"), text(accessor));
    checkMessage(loadError(folder.file("sparse.gltf")), folder.file("sparse.gltf"),
                 "accessor 0: sparse index 2 is past the count 2");
  }
  SECTION("external .bin in the file's folder loads") {
    TestGltf gltf;
    std::filesystem::create_directories(folder.path / "data");
    writeFile(folder.file("data/tri.bin"), gltf.buffer());
    gltf.uri = "data/tri.bin";
    writeFile(folder.file("ext.gltf"), gltf.text());
    CHECK(gs::loadGltf(folder.file("ext.gltf")).mesh.triangleCount() == 1);
  }
}

TEST_CASE("glTF skin joints: names, parents, world positions, skinned vertices", "[body_io]") {
  // Node 0 'hips' at (0, 1, 0) with child node 1 (unnamed) at (0, 0.5, 0) relative, and an
  // unrelated node 2 between them in no skin. The triangle is skinned: vertex 0 fully on joint 1,
  // whose inverse bind matrix is the identity, so it moves to joint 1's world position.
  TempFolder folder;
  std::vector<float> positions{0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::vector<uint32_t> indices{0, 1, 2};
  std::vector<uint8_t> joints{1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  std::vector<float> weights{1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  // Inverse bind matrices: joint 0 at (0, 1, 0) -> translate (0, -1, 0); joint 1 identity.
  std::vector<float> ibm{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1,
                         1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0,  0, 1};
  std::string buffer =
      bytesOf(positions) + bytesOf(indices) + bytesOf(joints) + bytesOf(weights) + bytesOf(ibm);
  std::string text = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,3]}],
    "nodes":[{"name":"hips","translation":[0,1,0],"children":[2]},
             {"translation":[0,0.25,0]},
             {"name":"between","translation":[0,0.25,0],"children":[1]},
             {"mesh":0,"skin":0,"translation":[100,0,0]}],
    "skins":[{"joints":[0,1],"inverseBindMatrices":4}],
    "meshes":[{"name":"tri","primitives":[{"attributes":{"POSITION":0,"JOINTS_0":2,
      "WEIGHTS_0":3},"indices":1}]}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"},
                 {"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"},
                 {"bufferView":2,"componentType":5121,"count":3,"type":"VEC4"},
                 {"bufferView":3,"componentType":5126,"count":3,"type":"VEC4"},
                 {"bufferView":4,"componentType":5126,"count":2,"type":"MAT4"}],
    "bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":12},
                   {"buffer":0,"byteOffset":48,"byteLength":12},
                   {"buffer":0,"byteOffset":60,"byteLength":48},
                   {"buffer":0,"byteOffset":108,"byteLength":128}],
    "buffers":[{"byteLength":236,"uri":")" +
                     dataUri(buffer) + R"("}]})";
  writeFile(folder.file("skin.gltf"), text);
  gs::Body body = gs::loadGltf(folder.file("skin.gltf"));
  REQUIRE(body.joints.size() == 2);
  CHECK(body.joints[0].name == "hips");
  CHECK(body.joints[0].parent == -1);
  CHECK(body.joints[0].position == glm::vec3(0, 1, 0));
  CHECK(body.joints[1].name == "joint1");
  CHECK(body.joints[1].parent == 0); // through the non-joint node 'between'
  CHECK(body.joints[1].position.y == Approx(1.5f));
  REQUIRE(body.mesh.positions.size() == 3);
  // Vertex 0: joint 1 world (0, 1.5, 0) * identity. Vertices 1, 2: joint 0 world * its inverse
  // bind = identity, so as stored; the skinned node's own translation (100, 0, 0) is ignored.
  CHECK(body.mesh.positions[0].y == Approx(1.5f));
  CHECK(body.mesh.positions[1] == glm::vec3(1, 0, 0));
  CHECK(body.mesh.positions[2] == glm::vec3(0, 1, 0));
}

TEST_CASE("glTF faults name the file and the item", "[body_io]") {
  TempFolder folder;
  std::string gltfPath = folder.file("body.gltf");

  SECTION("missing and empty files") {
    checkMessage(loadError(folder.file("none.glb")), folder.file("none.glb"), "cannot open");
    for (const char* name : {"empty.glb", "empty.gltf", "empty.obj"}) {
      writeFile(folder.file(name), "");
      checkMessage(loadError(folder.file(name)), folder.file(name), "empty file");
    }
    checkMessage(loadError(folder.file("body.ply")), folder.file("body.ply"),
                 "unsupported file type '.ply'");
  }
  SECTION("malformed JSON") {
    writeFile(gltfPath, R"({"asset":{"version":"2.0"},"meshes":[)");
    checkMessage(loadError(gltfPath), gltfPath, "malformed JSON");
    writeFile(gltfPath, "[1, 2]");
    checkMessage(loadError(gltfPath), gltfPath, "malformed JSON: the top level is not an object");
  }
  SECTION("truncated .glb") {
    gs::ExportScene scene;
    scene.meshes.push_back(cubeMesh("cube", {}));
    std::string good = folder.file("good.glb");
    gs::saveGltf(scene, good);
    std::string bytes = readFile(good);
    std::string path = folder.file("cut.glb");
    writeFile(path, bytes.substr(0, bytes.size() - 40));
    checkMessage(loadError(path), path,
                 "truncated .glb: the header length " + std::to_string(bytes.size()) +
                     " does not match the file size " + std::to_string(bytes.size() - 40));
    // Header length fixed up to the cut size: now the BIN chunk runs past the end.
    std::string cut = bytes.substr(0, bytes.size() - 40);
    uint32_t length = uint32_t(cut.size());
    std::memcpy(cut.data() + 8, &length, 4);
    writeFile(path, cut);
    checkMessage(loadError(path), path, "truncated .glb: chunk 1");
    checkMessage(loadError(path), path, "runs past the end of the file");
    writeFile(path, bytes.substr(0, 7));
    checkMessage(loadError(path), path, "truncated .glb: 7 bytes");
    std::string notGlb = bytes;
    notGlb[0] = 'x';
    writeFile(path, notGlb);
    checkMessage(loadError(path), path, "not a binary glTF");
    // A text glTF named .glb is read by its content.
    writeFile(path, TestGltf().text());
    CHECK(gs::loadGltf(path).mesh.triangleCount() == 1);
  }
  SECTION("accessor past its bufferView, bufferView past its buffer") {
    TestGltf gltf;
    gltf.positionCount = 4; // 4 * 12 bytes, the view holds 36
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "accessor 0: byteOffset 0 + count 4 * stride 12 is past the end of bufferView 0 "
                 "(36 bytes)");
    gltf = TestGltf();
    gltf.positionViewLength = 400;
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "bufferView 0: byteOffset 0 + byteLength 400 is past the end of buffer 0");
    gltf = TestGltf();
    gltf.positionCount = 1000000000000; // a count whose byte size would overflow 32 bits
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "accessors[0].count = 1000000000000 is not an integer in [0, 4294967295]");
    gltf.positionCount = 4000000000; // fits the JSON check, not the bufferView
    checkMessage(gltfError(folder, gltf), gltfPath, "accessor 0: byteOffset 0 + count");
  }
  SECTION("index past the vertex count") {
    TestGltf gltf;
    gltf.indices = {0, 1, 5};
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "accessor 1: index 5 is past the vertex count 3");
    gltf = TestGltf();
    gltf.indices = {0, 1, 2, 0};
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "mesh 'tri' primitive 0: 4 corners is not a multiple of 3 for TRIANGLES");
  }
  SECTION("no triangles") {
    TestGltf gltf;
    gltf.mode = 0; // POINTS
    checkMessage(gltfError(folder, gltf), gltfPath, "no triangles");
    gltf.mode = 1; // LINES
    checkMessage(gltfError(folder, gltf), gltfPath, "no triangles");
    gltf = TestGltf();
    gltf.nodes = R"([{"name":"empty"}])"; // a scene with no mesh
    checkMessage(gltfError(folder, gltf), gltfPath, "no triangles");
  }
  SECTION("non-finite positions") {
    TestGltf gltf;
    gltf.positions[4] = std::nanf("");
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "mesh 'tri' primitive 0: vertex 1 has a non-finite position");
    gltf.positions[4] = INFINITY;
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "mesh 'tri' primitive 0: vertex 1 has a non-finite position");
  }
  SECTION("required geometry compression extensions") {
    TestGltf gltf;
    gltf.extra = R"(,"extensionsUsed":["KHR_draco_mesh_compression"],)"
                 R"("extensionsRequired":["KHR_draco_mesh_compression"])";
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "requires the extension KHR_draco_mesh_compression, which is not supported");
  }
  SECTION("unsupported component types") {
    TestGltf gltf;
    gltf.indexComponentType = 5126; // FLOAT indices
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "accessor 1: indices component type 5126 (FLOAT) is not supported");
    gltf = TestGltf();
    gltf.positionComponentType = 5123; // UNSIGNED_SHORT positions (KHR_mesh_quantization)
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "accessor 0: POSITION component type 5123 (UNSIGNED_SHORT) is not supported");
  }
  SECTION("bad node references") {
    TestGltf gltf;
    gltf.nodes = R"([{"mesh":0,"children":[7]}])";
    checkMessage(gltfError(folder, gltf), gltfPath, "node 0: child 7 does not exist");
    gltf.nodes = R"([{"mesh":0,"children":[1]},{"children":[0]}])";
    checkMessage(gltfError(folder, gltf), gltfPath, "cycle");
    gltf.nodes = R"([{"mesh":3}])";
    checkMessage(gltfError(folder, gltf), gltfPath, "node 0: mesh 3 does not exist");
  }
  SECTION("URIs outside the file's folder are refused before reading") {
    // Each target exists and holds exactly the right bytes, so only the refusal stops the load.
    TestGltf gltf;
    std::filesystem::create_directories(folder.path / "sub");
    writeFile(folder.file("tri.bin"), gltf.buffer());
    std::string inner = folder.file("sub/body.gltf");
    gltf.uri = "../tri.bin";
    checkMessage(gltfError(folder, gltf, "sub/body.gltf"), inner,
                 "buffer 0: URI '../tri.bin' points outside the file's folder");
    gltf.uri = "a/../../tri.bin";
    checkMessage(gltfError(folder, gltf, "sub/body.gltf"), inner, "points outside");
    gltf.uri = "%2E%2E/tri.bin"; // percent-encoded ".."
    checkMessage(gltfError(folder, gltf, "sub/body.gltf"), inner, "points outside");
    gltf.uri = folder.file("tri.bin");
    checkMessage(gltfError(folder, gltf, "sub/body.gltf"), inner, "is an absolute path");
    gltf.uri = "file://" + folder.file("tri.bin");
    checkMessage(gltfError(folder, gltf, "sub/body.gltf"), inner, "is a file: URI");
    gltf.uri = "https://example.com/tri.bin";
    checkMessage(gltfError(folder, gltf, "sub/body.gltf"), inner, "is not a relative file path");
    // A symbolic link inside the folder that leads out of it passes the URI check but not the
    // file callbacks, which compare canonical paths.
    std::error_code linkError;
    std::filesystem::create_symlink(folder.path / "tri.bin", folder.path / "sub" / "link.bin",
                                    linkError);
    if (!linkError) {
      gltf.uri = "link.bin";
      checkMessage(gltfError(folder, gltf, "sub/body.gltf"), inner,
                   "resolves outside the file's folder");
    }
    gltf = TestGltf();
    gltf.extra = R"(,"images":[{"uri":"../../secret.png"}])";
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "image 0: URI '../../secret.png' points outside the file's folder");
    // The same URI checks apply to the JSON chunk of a .glb.
    gs::ExportScene scene;
    scene.meshes.push_back(cubeMesh("cube", {}));
    gs::saveGltf(scene, folder.file("good.glb"));
    std::string bytes = readFile(folder.file("good.glb"));
    std::string needle = R"("buffers":[{"byteLength")";
    size_t at = bytes.find(needle);
    REQUIRE(at != std::string::npos);
    // Same length replacement keeps the chunk sizes valid.
    std::string replacement = R"("buffers":[{"uri":"/etc/x","byteLength")";
    uint32_t jsonLength;
    std::memcpy(&jsonLength, bytes.data() + 12, 4);
    std::string json = bytes.substr(20, jsonLength);
    std::string trimmed = json;
    while (!trimmed.empty() && trimmed.back() == ' ')
      trimmed.pop_back();
    trimmed.replace(trimmed.find(needle), needle.size(), replacement);
    trimmed.append((4 - trimmed.size() % 4) % 4, ' ');
    std::string glb = bytes.substr(0, 12);
    uint32_t newJsonLength = uint32_t(trimmed.size());
    std::string chunkHeader(8, '\0');
    std::memcpy(chunkHeader.data(), &newJsonLength, 4);
    std::memcpy(chunkHeader.data() + 4, bytes.data() + 16, 4);
    glb += chunkHeader + trimmed + bytes.substr(20 + jsonLength);
    uint32_t total = uint32_t(glb.size());
    std::memcpy(glb.data() + 8, &total, 4);
    writeFile(folder.file("uri.glb"), glb);
    checkMessage(loadError(folder.file("uri.glb")), folder.file("uri.glb"),
                 "buffer 0: URI '/etc/x' is an absolute path");
  }
}

TEST_CASE("glTF limits: JSON nesting, deep node chains, accessors without data", "[body_io]") {
  TempFolder folder;
  std::string gltfPath = folder.file("body.gltf");
  SECTION("JSON nesting is bounded before tinygltf's recursive value parser runs") {
    TestGltf gltf;
    gltf.extra = ",\"extras\":" + std::string(60, '[') + std::string(60, ']');
    CHECK(gltfError(folder, gltf).empty()); // 61 levels with the top-level object: allowed
    gltf.extra = ",\"extras\":" + std::string(100000, '[') + std::string(100000, ']');
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "JSON nests arrays and objects deeper than 64 levels (at byte");
    // Brackets inside strings do not count.
    gltf.extra = ",\"extras\":{\"s\":\"" + std::string(1000, '[') + "\\\"\"}";
    CHECK(gltfError(folder, gltf).empty());
  }
  SECTION("a chain of 20000 nested joints loads with every parent right") {
    // Each joint node is the only child of the one before; a reader that walks up to find each
    // joint's parent joint is quadratic in the depth, one that recurses overflows its stack.
    const int depth = 20000;
    std::string nodes = "[{\"mesh\":0,\"skin\":0}";
    std::string joints;
    // Built with append: GCC 12 warns falsely (-Wrestrict) on a chain of string operator+.
    for (int i = 0; i < depth; ++i) {
      nodes.append(",{\"name\":\"j").append(std::to_string(i));
      nodes.append("\",\"translation\":[0,0.0001,0]");
      if (i + 1 < depth)
        nodes.append(",\"children\":[").append(std::to_string(i + 2)).append("]");
      nodes.append("}");
      joints.append(i ? "," : "").append(std::to_string(i + 1));
    }
    nodes += "]";
    TestGltf gltf;
    gltf.nodes = nodes;
    gltf.sceneNodes = "[0,1]";
    gltf.extra = ",\"skins\":[{\"joints\":[" + joints + "]}]";
    writeFile(gltfPath, gltf.text());
    gs::Body body = gs::loadBody(gltfPath);
    REQUIRE(body.joints.size() == size_t(depth));
    CHECK(body.joints[0].parent == -1);
    for (int i = 1; i < depth; ++i)
      if (body.joints[size_t(i)].parent != i - 1) {
        CAPTURE(i, body.joints[size_t(i)].parent);
        FAIL("wrong parent joint");
      }
    CHECK(body.joints.back().position.y == Approx(depth * 0.0001).epsilon(1e-3));
  }
  SECTION("giant, negative and fractional numbers where an index or size belongs") {
    // tinygltf would drop each of these silently (byteOffset -1 read as 0, mode 1e23 as
    // TRIANGLES, a child index past int as no child); they are named instead.
    TestGltf gltf;
    gltf.extra = R"(,"extensionsUsed":[])";
    gltf.nodes = R"([{"mesh":0,"children":[3000000000]}])";
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "nodes[0].children[0] = 3000000000 is not an integer in [0, 2147483647]");
    gltf.nodes = R"([{"mesh":1e300}])";
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "nodes[0].mesh = 1e+300 is not an integer in [0, 2147483647]");
    gltf.nodes = R"([{"mesh":0.5}])";
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "nodes[0].mesh = 0.5 is not an integer in [0, 2147483647]");
    gltf = TestGltf();
    gltf.mode = -1;
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "meshes[0].primitives[0].mode = -1 is not an integer in [0, 6]");
    gltf = TestGltf();
    gltf.sceneNodes = "[18446744073709551616]";
    checkMessage(gltfError(folder, gltf), gltfPath, "scenes[0].nodes[0] = 1.8446744073709552e+19");
    gltf = TestGltf();
    gltf.nodes = R"([{"mesh":0.0}])"; // tinygltf would drop even 2.0, losing the mesh
    checkMessage(gltfError(folder, gltf), gltfPath,
                 "nodes[0].mesh = 0.0 is not an integer in [0, 2147483647]");
  }
  SECTION("a file over 4 GiB is refused before it is read") {
    // A sparse file: 5 GiB long, no disk blocks.
    std::string big = folder.file("big.glb");
    writeFile(big, "glTF");
    std::filesystem::resize_file(big, uintmax_t(5) << 30);
    checkMessage(loadError(big), big,
                 "the file is 5368709120 bytes; files up to 4 GiB (4294967295 bytes) are read");
  }
  SECTION("an accessor without a bufferView is bounded") {
    std::string text =
        R"({"asset":{"version":"2.0"},"nodes":[{"mesh":0}],"meshes":[{"primitives":[)"
        R"({"attributes":{"POSITION":0}}]}],"accessors":[{"componentType":5126,)"
        R"("count":6000000,"type":"VEC3"}]})";
    writeFile(gltfPath, text);
    checkMessage(loadError(gltfPath), gltfPath,
                 "accessor 0: count 6000000 of VEC3 is too large for an accessor without a "
                 "bufferView (at most 5592405)");
  }
}

TEST_CASE("OBJ reads polygons, negative indices and every corner form", "[body_io]") {
  TempFolder folder;
  std::string path = folder.file("shape.OBJ");
  writeFile(path, "\xEF\xBB\xBF# a quad and a triangle\r\n"
                  "mtllib shape.mtl\n"
                  "o first\n"
                  "v 0 0 0\nv 1 0 0\nv 1 1 0\nv +0 1 0 1.0\n"
                  "vt 0 0\nvn 0 0 1\n"
                  "g group\n"
                  "usemtl skin\ns 1\n"
                  "f 1/1/1 2/1/1 3/1/1 4/1/1 # a quad\n"
                  "v 0 0 1e0\n"
                  "f -1//1 -4//1 -3//1\n"
                  "f\t5/1 2/1 3/1\n"
                  "l 1 2\n");
  gs::Body body = gs::loadBody(path);
  CHECK(body.name == "shape");
  REQUIRE(body.mesh.positions.size() == 5);
  CHECK(body.mesh.positions[4] == glm::vec3(0, 0, 1));
  CHECK(body.mesh.indices == std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 4, 1, 2, 4, 1, 2});
  CHECK(body.joints.empty());
}

TEST_CASE("OBJ faults name the line", "[body_io]") {
  TempFolder folder;
  std::string path = folder.file("body.obj");
  auto objError = [&](const std::string& text) {
    writeFile(path, text);
    return loadError(path);
  };
  std::string eight = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n";
  checkMessage(objError(eight + "f 1 2 3\n\n# comment\nf 1 2 40\n"), path,
               "line 12: face index 40 is past the vertex count 8");
  checkMessage(objError(eight + "f 1 0 3\n"), path, "line 9: face index 0 is invalid");
  checkMessage(objError(eight + "f 1 2 -9\n"), path, "line 9: face index -9 reaches before");
  checkMessage(objError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 3 2 1\nv 0 0 0\nf 1 2 5\n"), path,
               "line 7: face index 5 is past the vertex count 4");
  checkMessage(objError("v 0 0 0\nv 1 0.5.2 0\n"), path, "line 2: malformed number '0.5.2'");
  checkMessage(objError("v 0 0 0\nv 1 x 0\n"), path, "line 2: malformed number 'x'");
  checkMessage(objError("v 0 0\n"), path, "line 1: vertex 1 has 2 coordinates, needs 3");
  checkMessage(objError("v 0 0 0\nv 1 0 0\nv 0 nan 0\n"), path,
               "line 3: vertex 3 has a non-finite coordinate 'nan'");
  checkMessage(objError("v 0 0 0\nv 1 0 0\nv 0 inf 0\n"), path,
               "line 3: vertex 3 has a non-finite");
  // A number too large for a float is named, not turned into infinity.
  checkMessage(objError("v 0 0 0\nv 1 0 1e39\n"), path,
               "line 2: vertex coordinate '1e39' is out of float range");
  checkMessage(objError(eight + "f 1/x 2 3\n"), path, "line 9: malformed face corner '1/x'");
  checkMessage(objError(eight + "f 1 2\n"), path, "line 9: face has 2 corners, needs at least 3");
  checkMessage(objError(eight), path, "no faces");
  checkMessage(objError("# nothing but a comment\n"), path, "no faces");
}

TEST_CASE("OBJ reads a large file", "[body_io]") {
  // A 200 x 200 grid of quads written with saveObj and read back: many lines, no timing.
  TempFolder folder;
  gs::ExportScene scene;
  gs::ExportMesh grid;
  const uint32_t n = 201;
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t i = 0; i < n; ++i)
      grid.positions.push_back({float(i) * 0.01f, float(j) * 0.01f, 0.0f});
  for (uint32_t j = 0; j + 1 < n; ++j)
    for (uint32_t i = 0; i + 1 < n; ++i) {
      uint32_t a = j * n + i;
      grid.indices.insert(grid.indices.end(), {a, a + 1, a + n, a + 1, a + n + 1, a + n});
    }
  scene.meshes.push_back(grid);
  gs::saveObj(scene, folder.file("grid.obj"));
  gs::Body body = gs::loadObj(folder.file("grid.obj"));
  CHECK(body.mesh.triangleCount() == 80000);
  CHECK(body.mesh.positions == grid.positions);
  CHECK(body.mesh.indices == grid.indices);
}
