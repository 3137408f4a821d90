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
// outside the file's own folder (absolute path, `..`, or a `file:` URI). Body::name is the file
// stem ("body" for "dir/body.glb").
Body loadBody(const std::string& path);

// glTF 2.0, text or binary (chosen by the file's first bytes: a text glTF named .glb loads, a .glb
// that is neither is reported as a broken GLB). Primitives of
// mode TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN are kept (strips and fans become triangle
// lists), POINTS and LINES are skipped; non-indexed primitives get sequential indices; a node
// transform with a negative determinant flips the winding back to counter-clockwise. The scene is
// the default scene, else scene 0, else every root node.
//
// Skinned primitives (node with a skin, JOINTS_0 and WEIGHTS_0) are placed in the pose the scene's
// node transforms describe, by linear blend skinning with jointWorld * inverseBindMatrix; the
// skinned node's own transform is ignored, as the glTF spec says. In a static file this is the
// bind pose, where that product is the identity and the positions are used as stored.
//
// Joints: every joint of every skin (a node listed twice is kept once), named by the node's name
// or "joint<N>" (N = index in Body::joints) when it has none. Joint::position is the translation
// of the joint node's world transform in the scene's node hierarchy (not inverse(IBM), which
// differs when a file stores a pose other than the bind pose); Joint::parent is the nearest
// ancestor node that is also a joint. A file without skins gives no joints, even with nodes.
// Morph targets and KHR_* extensions are not applied; a file that requires a geometry extension
// (Draco, meshopt, KHR_mesh_quantization, instancing) is refused. See docs/formats-bodies.md.
Body loadGltf(const std::string& path);

// Wavefront OBJ: `v` (extra numbers after x y z, such as w or vertex colours, are ignored) and `f`
// (v, v/vt, v//vn, v/vt/vn; negative indices count back from the last vertex; polygons are
// fan-triangulated). Every other statement (o, g, s, vt, vn, usemtl, mtllib, l, p, ...) and `#`
// comments are ignored. A face may only use vertices defined above it. Faults name the line:
// "body.obj: line 12: face index 40 is past the vertex count 8". Gives no joints.
Body loadObj(const std::string& path);

// Reads a whole file. Throws InputError "<path>: cannot open the file" or "<path>: empty file".
std::string readWholeFile(const std::string& path);

// One mesh to export. normals and uvs are empty or positions.size() long. uvs use the glTF
// convention (origin at the image's top left, v down); saveObj writes vt = (u, 1 - v).
// Normals are normalised on export; a zero or non-finite normal is written as (0, 1, 0).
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
// Each mesh becomes one node, one mesh with one primitive (POSITION with min/max, NORMAL and
// TEXCOORD_0 when present, uint32 indices) and one metallic-roughness material (factors clamped
// to [0, 1]; alphaMode BLEND when baseColor.a < 1). Joints become a node hierarchy (translation
// relative to the parent joint).
// Throws InputError "<path>: <fault>" for a mesh that would make an invalid file: no triangles,
// an index past the vertex count, a non-finite position or uv, mismatched array sizes, or a joint
// whose parent is out of range or forms a cycle.
void saveGltf(const ExportScene& scene, const std::string& path);

// Writes Wavefront OBJ (positions, normals, uvs when present; one `o` per mesh, whitespace in
// names replaced by '_'; joints are not written). Atomic. Same faults as saveGltf.
void saveObj(const ExportScene& scene, const std::string& path);

namespace detail {
// Shared by saveGltf and saveObj. Throws InputError "<path>: mesh <i> '<name>': <fault>" when the
// mesh cannot be written as a valid file (see saveGltf).
void checkExportMesh(const ExportMesh& mesh, size_t meshIndex, const std::string& path);
// Throws InputError "<path>: joint <i> '<name>': <fault>" for a parent out of range or a cycle.
void checkExportJoints(const std::vector<Joint>& joints, const std::string& path);
// n normalised, or (0, 1, 0) when n is zero or not finite.
glm::vec3 exportNormal(glm::vec3 n);
} // namespace detail

} // namespace gs
