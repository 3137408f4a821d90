#pragma once
// Body and garment file I/O: glTF 2.0 (.gltf, .glb) through tinygltf, and Wavefront OBJ.
// All positions are metres, Y up, the character facing +Z.
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "mesh.h"

namespace gs {

// Loads a body by extension (.gltf, .glb, .obj; case-insensitive). Every mesh of the default scene
// (or scene 0) is merged with its node's world transform applied; skin joints are kept with their
// names and bind-pose world positions. Throws InputError "<file>: <fault>" for every fault: a
// missing or unreadable file, a truncated or malformed file, an accessor out of range, an index
// past the vertex count, no triangles, a non-finite position, or a buffer or image URI that points
// outside the file's own folder (absolute path, `..`, or a `file:` URI).
Body loadBody(const std::string& path);
Body loadGltf(const std::string& path);
Body loadObj(const std::string& path);

// One mesh to export. normals and uvs are empty or positions.size() long.
struct ExportMesh {
  std::string name;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec2> uvs;
  std::vector<uint32_t> indices;
  glm::vec4 baseColor{0.8f, 0.8f, 0.8f, 1.0f}; // linear RGBA
  float metallic = 0.0f;
  float roughness = 0.8f;
  bool doubleSided = false;
};

struct ExportScene {
  std::vector<ExportMesh> meshes;
  std::vector<Joint> joints; // exported as a node hierarchy (named nodes, no skin) when non-empty
  std::string generator = "garmentsketch";
};

// Writes a binary glTF (.glb) or a .gltf with an embedded base64 buffer, chosen by extension,
// that passes the Khronos glTF validator with no errors. Written atomically (engine/file_util.h).
void saveGltf(const ExportScene& scene, const std::string& path);

// Writes Wavefront OBJ (positions, normals, uvs when present; one `o` per mesh). Atomic.
void saveObj(const ExportScene& scene, const std::string& path);

} // namespace gs
