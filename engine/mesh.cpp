#include "mesh.h"

#include <algorithm>
#include <numeric>
#include <unordered_map>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "huge_pages.h"
#include "parallel.h"

namespace gs {

void Bounds::extend(glm::vec3 p) {
  min = glm::min(min, p);
  max = glm::max(max, p);
}

Bounds computeBounds(const TriangleMesh& mesh) {
  Bounds bounds;
  for (uint32_t index : mesh.indices)
    bounds.extend(mesh.positions[index]);
  return bounds;
}

std::vector<glm::vec3> computeVertexNormals(const TriangleMesh& mesh) {
  std::vector<glm::vec3> normals;
  computeVertexNormals(mesh, normals);
  return normals;
}

void computeVertexNormals(const TriangleMesh& mesh, std::vector<glm::vec3>& normals) {
  const size_t vertexCount = mesh.positions.size(), corners = mesh.indices.size() / 3 * 3;
  resizeHuge(normals, vertexCount);
  // Each thread owns a range of vertices and walks all triangles in order, adding only to the
  // vertices it owns: every vertex then sums its triangles in triangle order, as a serial loop
  // would, so the result does not depend on the thread count. The walk over the indices is cheap
  // next to the cross products, which a thread computes only for triangles it touches.
  const unsigned threads =
      unsigned(std::min<size_t>(defaultThreadCount(), std::max<size_t>(1, corners / (3 << 16))));
  const size_t share = (vertexCount + threads - 1) / std::max(1u, threads);
  parallelFor(threads, 1, threads, [&](size_t part) {
    const uint32_t lo = uint32_t(std::min(vertexCount, part * share));
    const uint32_t hi = uint32_t(std::min(vertexCount, (part + 1) * share));
    const uint32_t span = hi - lo;
    const uint32_t* index = mesh.indices.data();
    const glm::vec3* p = mesh.positions.data();
    glm::vec3* out = normals.data();
    std::fill(out + lo, out + hi, glm::vec3(0.0f));
    for (size_t t = 0; t < corners; t += 3) {
      uint32_t a = index[t], b = index[t + 1], c = index[t + 2];
      // Unsigned wrap-around makes each test one comparison.
      bool ownA = a - lo < span, ownB = b - lo < span, ownC = c - lo < span;
      if (!(ownA | ownB | ownC))
        continue;
      // The cross product's length is twice the area, so summing it weights by area.
      glm::vec3 n = glm::cross(p[b] - p[a], p[c] - p[a]);
      if (ownA)
        out[a] += n;
      if (ownB)
        out[b] += n;
      if (ownC)
        out[c] += n;
    }
    for (uint32_t v = lo; v < hi; ++v) {
      float length = glm::length(out[v]);
      out[v] = length > 0.0f ? out[v] / length : glm::vec3(0.0f);
    }
  });
}

int Body::findJoint(const std::string& jointName) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == jointName)
      return int(i);
  return -1;
}

namespace {

struct Vec3Hash {
  size_t operator()(const glm::vec3& v) const {
    auto bits = [](float f) {
      uint32_t u;
      static_assert(sizeof u == sizeof f);
      __builtin_memcpy(&u, &f, sizeof u);
      return size_t(u);
    };
    return bits(v.x) * 73856093u ^ bits(v.y) * 19349663u ^ bits(v.z) * 83492791u;
  }
};

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

} // namespace

MeshTopology analyzeTopology(const TriangleMesh& mesh) {
  MeshTopology topology;
  // Weld by exact position so that split normals or UV seams do not count as boundaries.
  std::unordered_map<glm::vec3, uint32_t, Vec3Hash> weldIndex;
  std::vector<uint32_t> welded(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    welded[i] = weldIndex.emplace(mesh.positions[i], uint32_t(weldIndex.size())).first->second;
  topology.weldedVertices = weldIndex.size();

  size_t triangles = mesh.triangleCount();
  std::unordered_map<uint64_t, std::pair<uint32_t, uint32_t>> edges; // key -> (uses, first tri)
  edges.reserve(triangles * 2);
  std::vector<uint32_t> parent(triangles);
  std::iota(parent.begin(), parent.end(), 0u);
  std::vector<bool> degenerate(triangles, false);
  for (uint32_t t = 0; t < triangles; ++t) {
    uint32_t v[3] = {welded[mesh.indices[3 * t]], welded[mesh.indices[3 * t + 1]],
                     welded[mesh.indices[3 * t + 2]]};
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
      topology.degenerateTriangles++;
      degenerate[t] = true;
      continue;
    }
    for (int e = 0; e < 3; ++e) {
      uint32_t a = std::min(v[e], v[(e + 1) % 3]), b = std::max(v[e], v[(e + 1) % 3]);
      auto [it, inserted] = edges.try_emplace(uint64_t(a) << 32 | b, 0u, t);
      it->second.first++;
      if (!inserted)
        parent[findRoot(parent, t)] = findRoot(parent, it->second.second);
    }
  }
  for (const auto& [key, use] : edges) {
    if (use.first == 1)
      topology.boundaryEdges++;
    else if (use.first > 2)
      topology.nonManifoldEdges++;
  }
  for (uint32_t t = 0; t < triangles; ++t)
    if (!degenerate[t] && findRoot(parent, t) == t)
      topology.components++;
  return topology;
}

} // namespace gs
