#pragma once
// Triangle meshes and bodies. Units are metres, frame is Y up with the character facing +Z (its
// left is +X), soles at the lowest y. Triangles wind counter-clockwise seen from outside.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace gs {

struct TriangleMesh {
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices; // 3 per triangle, each < positions.size()

  size_t triangleCount() const { return indices.size() / 3; }
};

struct Bounds {
  glm::vec3 min{std::numeric_limits<float>::max()};
  glm::vec3 max{-std::numeric_limits<float>::max()};

  bool empty() const { return min.x > max.x; }
  glm::vec3 extent() const { return max - min; }
  glm::vec3 centre() const { return (min + max) * 0.5f; }
  void extend(glm::vec3 p);
};

Bounds computeBounds(const TriangleMesh& mesh);

// Area-weighted vertex normals (unit length; zero for a vertex with no non-degenerate triangle).
std::vector<glm::vec3> computeVertexNormals(const TriangleMesh& mesh);
// The same into `normals`, reusing its storage (every entry is overwritten).
void computeVertexNormals(const TriangleMesh& mesh, std::vector<glm::vec3>& normals);

// Edge topology after welding vertices that share a position exactly.
struct MeshTopology {
  size_t weldedVertices = 0;
  size_t boundaryEdges = 0;    // edges used by one triangle
  size_t nonManifoldEdges = 0; // edges used by three or more triangles
  size_t components = 0;       // edge-connected triangle components
  size_t degenerateTriangles = 0;

  bool closed() const { return boundaryEdges == 0 && nonManifoldEdges == 0; }
};

MeshTopology analyzeTopology(const TriangleMesh& mesh);

// A skeleton joint in the bind pose, position in world space (metres).
struct Joint {
  std::string name;
  glm::vec3 position{0.0f};
  int parent = -1; // index into Body::joints, -1 for a root
};

struct Body {
  std::string name;
  TriangleMesh mesh;
  std::vector<Joint> joints;

  // Index of the joint called `name`, or -1.
  int findJoint(const std::string& jointName) const;
};

} // namespace gs
