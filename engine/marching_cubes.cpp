// Marching cubes (Lorensen & Cline 1987), bit-parallel over words of 32 nodes of a row
// (engine/shared/marching_cubes_words.h): classify every node into below/defined bit words, then
// per row count crossings and busy cubes with a few bitwise operations per 32 nodes, prefix-sum
// the per-row counts into output offsets, and write vertices and triangles row by row in
// parallel. Empty space costs a handful of operations per word, which is what lets this run at
// the speed of flying edges (Schroeder, Maynard & Geveci 2015) without its per-edge passes. Rows
// are independent in every pass, the GPU's decomposition too (compute/shaders/marching_cubes.comp
// runs the same word logic), and the prefix sums make the output order the documented one
// whatever the thread count.
#include "marching_cubes.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include <glm/common.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "error.h"
#include "huge_pages.h"
#include "marching_cubes_table.h"
#include "parallel.h"
#include "shared/marching_cubes_words.h"

namespace gs {
namespace {

using shared::kMcWordBits;
using shared::mcBitCount;
using shared::mcBusyCubes;
using shared::mcCrossings;
using shared::mcCubeCase;
using shared::mcNextNode;
using shared::mcVertexRank;

struct Crossings {
  uint32_t x = 0, y = 0, z = 0;
  uint32_t any() const { return x | y | z; }
  uint32_t count() const { return mcBitCount(x) + mcBitCount(y) + mcBitCount(z); }
};

class Mesher {
public:
  Mesher(const ScalarField& field, const MarchingCubesOptions& options)
      : field_(field), options_(options), gridDims_(field.grid.dims),
        boxMin_(glm::clamp(options.boxMin, glm::ivec3(0), gridDims_)),
        dims_(glm::clamp(options.boxMax, boxMin_, gridDims_) - boxMin_),
        rowCount_(size_t(dims_.y) * size_t(dims_.z)),
        words_((size_t(dims_.x) + kMcWordBits - 1) / kMcWordBits) {}

  IsoSurface run();

private:
  void classify(size_t row);
  void count(size_t row);
  void writeVertices(size_t row, IsoSurface& out) const;
  void writeTriangles(size_t row, IsoSurface& out) const;
  glm::vec3 gradient(int i, int j, int k) const;

  // Words of a row, or zeros (all undefined) for rows outside the grid.
  uint32_t below(size_t row, size_t w) const { return w < words_ ? below_[row * words_ + w] : 0u; }
  uint32_t defined(size_t row, size_t w) const {
    return w < words_ ? defined_[row * words_ + w] : 0u;
  }
  bool hasRowAbove(size_t row) const { return int(row % size_t(dims_.y)) + 1 < dims_.y; }
  bool hasRowBehind(size_t row) const { return int(row / size_t(dims_.y)) + 1 < dims_.z; }
  Crossings crossings(size_t row, size_t w) const;
  // Bits of the cubes with triangles in word w of cube row `row` (which must have cubes), and
  // the below words of the cube's eight corners.
  uint32_t busyCubes(size_t row, size_t w, uint32_t corners[8]) const;

  const ScalarField& field_;
  MarchingCubesOptions options_;
  glm::ivec3 gridDims_; // the whole field's
  glm::ivec3 boxMin_;   // first node of the box; rows, words and cubes below are the box's
  glm::ivec3 dims_;     // nodes of the box per axis
  size_t rowCount_;
  size_t words_; // per row
  // rowCount_ * words_ each, every element written before it is read, so left uninitialised.
  HugeArray<uint32_t> below_, defined_;
  HugeArray<uint8_t> wordVertices_; // crossings per word (at most 96)
  std::vector<uint64_t> vertexStart_, triangleStart_;
};

void Mesher::classify(size_t row) {
  const size_t nx = size_t(dims_.x);
  const int j = int(row % size_t(dims_.y)), k = int(row / size_t(dims_.y));
  const float* values =
      field_.values.data() + field_.grid.index(boxMin_.x, boxMin_.y + j, boxMin_.z + k);
  const float iso = options_.isoValue;
  for (size_t w = 0; w < words_; ++w) {
    const size_t first = w * kMcWordBits, n = std::min<size_t>(kMcWordBits, nx - first);
    const float* v = values + first;
    uint32_t b = 0, d = 0;
    size_t i = 0;
#if defined(__SSE2__)
    const __m128 isoV = _mm_set1_ps(iso);
    for (; i + 4 <= n; i += 4) {
      __m128 s = _mm_loadu_ps(v + i);
      // Ordered comparisons: false for NaN, as the scalar path below.
      b |= uint32_t(_mm_movemask_ps(_mm_cmplt_ps(s, isoV))) << i;
      d |= uint32_t(_mm_movemask_ps(_mm_cmpord_ps(s, s))) << i;
    }
#endif
    for (; i < n; ++i) {
      b |= uint32_t(v[i] < iso) << i;
      d |= uint32_t(!std::isnan(v[i])) << i;
    }
    below_[row * words_ + w] = b;
    defined_[row * words_ + w] = d;
  }
}

Crossings Mesher::crossings(size_t row, size_t w) const {
  const uint32_t b = below(row, w), d = defined(row, w);
  Crossings c;
  c.x = mcCrossings(b, d, mcNextNode(b, below(row, w + 1)), mcNextNode(d, defined(row, w + 1)));
  if (hasRowAbove(row))
    c.y = mcCrossings(b, d, below(row + 1, w), defined(row + 1, w));
  if (hasRowBehind(row))
    c.z = mcCrossings(b, d, below(row + size_t(dims_.y), w), defined(row + size_t(dims_.y), w));
  return c;
}

uint32_t Mesher::busyCubes(size_t row, size_t w, uint32_t corners[8]) const {
  const size_t rows[4] = {row, row + 1, row + size_t(dims_.y), row + size_t(dims_.y) + 1};
  uint32_t allDefined = ~0u;
  for (int r = 0; r < 4; ++r) {
    uint32_t b = below(rows[r], w), d = defined(rows[r], w);
    corners[2 * r] = b;
    corners[2 * r + 1] = mcNextNode(b, below(rows[r], w + 1));
    allDefined &= d & mcNextNode(d, defined(rows[r], w + 1));
  }
  return mcBusyCubes(corners[0], corners[1], corners[2], corners[3], corners[4], corners[5],
                     corners[6], corners[7], allDefined);
}

void Mesher::count(size_t row) {
  uint64_t vertices = 0, triangles = 0;
  for (size_t w = 0; w < words_; ++w) {
    uint32_t n = crossings(row, w).count();
    wordVertices_[row * words_ + w] = uint8_t(n);
    vertices += n;
  }
  if (hasRowAbove(row) && hasRowBehind(row)) {
    uint32_t corners[8];
    for (size_t w = 0; w < words_; ++w)
      for (uint32_t busy = busyCubes(row, w, corners); busy; busy &= busy - 1) {
        uint32_t c =
            mcCubeCase(corners[0], corners[1], corners[2], corners[3], corners[4], corners[5],
                       corners[6], corners[7], uint32_t(std::countr_zero(busy)));
        triangles += mc::kCaseTable.triangleCount[c];
      }
  }
  vertexStart_[row + 1] = vertices;
  triangleStart_[row + 1] = triangles;
}

// Central differences, one-sided at the border or beside an undefined sample.
glm::vec3 Mesher::gradient(int i, int j, int k) const {
  const glm::ivec3 at(i, j, k);
  const float centre = field_.at(i, j, k);
  const float h = field_.grid.voxel;
  glm::vec3 g(0.0f);
  for (int axis = 0; axis < 3; ++axis) {
    glm::ivec3 lower = at, upper = at;
    lower[axis] -= 1;
    upper[axis] += 1;
    float below = at[axis] > 0 ? field_.at(lower.x, lower.y, lower.z) : NAN;
    float above = at[axis] + 1 < gridDims_[axis] ? field_.at(upper.x, upper.y, upper.z) : NAN;
    bool hasBelow = !std::isnan(below), hasAbove = !std::isnan(above);
    if (hasBelow && hasAbove)
      g[axis] = (above - below) / (2.0f * h);
    else if (hasAbove)
      g[axis] = (above - centre) / h;
    else if (hasBelow)
      g[axis] = (centre - below) / h;
  }
  return g;
}

void Mesher::writeVertices(size_t row, IsoSurface& out) const {
  if (vertexStart_[row + 1] == vertexStart_[row])
    return;
  const int j = boxMin_.y + int(row % size_t(dims_.y)), k = boxMin_.z + int(row / size_t(dims_.y));
  const size_t strides[3] = {1, size_t(gridDims_.x), size_t(gridDims_.x) * size_t(gridDims_.y)};
  const float* values = field_.values.data();
  const float iso = options_.isoValue;
  size_t vertex = vertexStart_[row];
  for (size_t w = 0; w < words_; ++w) {
    const Crossings c = crossings(row, w);
    const uint32_t masks[3] = {c.x, c.y, c.z};
    for (uint32_t any = c.any(); any; any &= any - 1) {
      const uint32_t bit = uint32_t(std::countr_zero(any));
      const int i = boxMin_.x + int(w * kMcWordBits + bit);
      const size_t node = field_.grid.index(i, j, k);
      const glm::vec3 origin = field_.grid.position(i, j, k);
      for (int axis = 0; axis < 3; ++axis) {
        if (!((masks[axis] >> bit) & 1u))
          continue;
        const float f0 = values[node], f1 = values[node + strides[axis]];
        const float t = (iso - f0) / (f1 - f0);
        glm::vec3 p = origin;
        p[axis] += t * field_.grid.voxel;
        out.mesh.positions[vertex] = p;
        if (options_.normals) {
          glm::ivec3 next(i, j, k);
          next[axis] += 1;
          glm::vec3 g = gradient(i, j, k) * (1.0f - t) + gradient(next.x, next.y, next.z) * t;
          float length = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
          out.normals[vertex] = length > 0.0f ? g / length : glm::vec3(0.0f);
        }
        ++vertex;
      }
    }
  }
}

void Mesher::writeTriangles(size_t row, IsoSurface& out) const {
  if (triangleStart_[row + 1] == triangleStart_[row])
    return;
  const size_t rows[4] = {row, row + 1, row + size_t(dims_.y), row + size_t(dims_.y) + 1};
  uint64_t cursor[4]; // id of the first vertex of word w in each of the four rows
  for (int r = 0; r < 4; ++r)
    cursor[r] = vertexStart_[rows[r]];
  uint32_t* index = out.mesh.indices.data() + 3 * triangleStart_[row];
  uint32_t corners[8];
  for (size_t w = 0; w < words_; ++w) {
    uint32_t busy = busyCubes(row, w, corners);
    if (busy) {
      Crossings here[4], next[4];
      bool haveNext = false;
      for (int r = 0; r < 4; ++r)
        here[r] = crossings(rows[r], w);
      for (; busy; busy &= busy - 1) {
        const uint32_t bit = uint32_t(std::countr_zero(busy));
        const uint32_t c = mcCubeCase(corners[0], corners[1], corners[2], corners[3], corners[4],
                                      corners[5], corners[6], corners[7], bit);
        uint32_t ids[mc::kEdges];
        const uint32_t edgeMask = mc::kCaseTable.edgeMask[c];
        for (int e = 0; e < mc::kEdges; ++e) {
          if (!((edgeMask >> e) & 1u))
            continue;
          const int corner = mc::kEdgeLowerCorner[e];
          const int r = corner >> 1;
          const uint32_t axis = uint32_t(mc::edgeAxis(e)), nodeBit = bit + uint32_t(corner & 1);
          if (nodeBit < kMcWordBits) {
            ids[e] =
                uint32_t(cursor[r] + mcVertexRank(here[r].x, here[r].y, here[r].z, nodeBit, axis));
          } else { // node i + 1 opens the next word
            if (!haveNext) {
              for (int q = 0; q < 4; ++q)
                next[q] = crossings(rows[q], w + 1);
              haveNext = true;
            }
            ids[e] = uint32_t(cursor[r] + wordVertices_[rows[r] * words_ + w] +
                              mcVertexRank(next[r].x, next[r].y, next[r].z, 0, axis));
          }
        }
        const int8_t* triangle = mc::kCaseTable.triangles[c].data();
        for (int s = 0; s < 3 * mc::kCaseTable.triangleCount[c]; ++s)
          *index++ = ids[triangle[s]];
      }
    }
    for (int r = 0; r < 4; ++r)
      cursor[r] += wordVertices_[rows[r] * words_ + w];
  }
}

IsoSurface Mesher::run() {
  if (dims_.x <= 0 || dims_.y <= 0 || dims_.z <= 0)
    return {};
  const size_t wordCount = rowCount_ * words_;
  below_ = HugeArray<uint32_t>(wordCount);
  defined_ = HugeArray<uint32_t>(wordCount);
  wordVertices_ = HugeArray<uint8_t>(wordCount);
  vertexStart_.assign(rowCount_ + 1, 0);
  triangleStart_.assign(rowCount_ + 1, 0);
  parallelFor(rowCount_, 64, options_.threads, [&](size_t row) { classify(row); });
  parallelFor(rowCount_, 64, options_.threads, [&](size_t row) { count(row); });
  for (size_t r = 0; r < rowCount_; ++r) {
    vertexStart_[r + 1] += vertexStart_[r];
    triangleStart_[r + 1] += triangleStart_[r];
  }
  const uint64_t vertices = vertexStart_[rowCount_], triangles = triangleStart_[rowCount_];
  if (vertices > std::numeric_limits<uint32_t>::max())
    throw InputError("marching cubes: the surface would have " + std::to_string(vertices) +
                     " vertices, more than 32-bit indices can address");

  IsoSurface out;
  allocateHuge(out.mesh.positions, vertices, glm::vec3(0.0f));
  allocateHuge(out.mesh.indices, 3 * triangles, uint32_t(0));
  if (options_.normals)
    allocateHuge(out.normals, vertices, glm::vec3(0.0f));
  parallelFor(rowCount_, 64, options_.threads, [&](size_t row) {
    writeVertices(row, out);
    writeTriangles(row, out);
  });
  return out;
}

} // namespace

IsoSurface marchingCubes(const ScalarField& field, const MarchingCubesOptions& options) {
  const glm::ivec3 dims = field.grid.dims;
  if (dims.x < 2 || dims.y < 2 || dims.z < 2)
    throw InputError("marching cubes: grid " + std::to_string(dims.x) + "x" +
                     std::to_string(dims.y) + "x" + std::to_string(dims.z) +
                     " needs at least 2 samples on every axis");
  if (field.values.size() != field.grid.sampleCount())
    throw InputError("marching cubes: the field has " + std::to_string(field.values.size()) +
                     " samples, but its grid has " + std::to_string(field.grid.sampleCount()));
  return Mesher(field, options).run();
}

} // namespace gs
