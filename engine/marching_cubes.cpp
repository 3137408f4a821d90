// Marching cubes (Lorensen & Cline 1987) in three passes over rows of nodes, in the manner of
// flying edges (Schroeder, Maynard & Geveci 2015): classify every node, find each row's crossing
// edges and the span of x where they lie, prefix-sum the per-row counts into output offsets, then
// write vertices and triangles row by row in parallel. Rows are independent in every pass, which
// is what lets both passes use all threads and is also the GPU's decomposition; the prefix sums
// make the output order the documented one whatever the thread count.
#include "marching_cubes.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "error.h"
#include "huge_pages.h"
#include "marching_cubes_table.h"
#include "parallel.h"

namespace gs {
namespace {

// Node codes: bit 0 = below the iso value, bit 1 = defined (not NaN).
constexpr uint8_t kBelow = 1;
constexpr uint8_t kDefined = 2;

// 1 when the edge between nodes with codes a and b changes sign with both ends defined.
inline uint8_t crosses(uint8_t a, uint8_t b) {
  return uint8_t(((a & b) >> 1) & (a ^ b) & 1);
}

inline int bitCount3(uint8_t mask) {
  return (mask & 1) + ((mask >> 1) & 1) + (mask >> 2);
}

struct RowSpan {
  uint32_t vertices = 0;
  uint32_t triangles = 0;
  int first = std::numeric_limits<int>::max(); // lowest i with a crossing edge, or max()
  int last = -1;                               // highest such i, or -1
};

class Mesher {
public:
  Mesher(const ScalarField& field, const MarchingCubesOptions& options)
      : field_(field), options_(options), dims_(field.grid.dims),
        rowCount_(size_t(dims_.y) * dims_.z), plane_(size_t(dims_.x) * dims_.y) {}

  IsoSurface run();

private:
  void classify();
  void findCrossings(size_t row);
  void countTriangles(size_t row);
  void writeVertices(size_t row, IsoSurface& out) const;
  void writeTriangles(size_t row, IsoSurface& out) const;
  glm::vec3 gradient(int i, int j, int k) const;
  // The cube span [lo, hi] that can hold triangles in cube row `row`, empty when lo > hi.
  void cubeSpan(size_t row, int& lo, int& hi) const;

  const ScalarField& field_;
  MarchingCubesOptions options_;
  glm::ivec3 dims_;
  size_t rowCount_;
  size_t plane_;
  std::vector<uint8_t> codes_;     // per node, see kBelow and kDefined
  std::vector<uint8_t> edgeMasks_; // per node: bit a = its edge towards +axis a crosses
  std::vector<RowSpan> spans_;
  std::vector<uint64_t> vertexStart_, triangleStart_;
};

void Mesher::classify() {
  allocateHuge(codes_, field_.values.size(), uint8_t(0));
  const float iso = options_.isoValue;
  parallelForChunks(size_t(dims_.z), 1, options_.threads, [&](size_t k0, size_t k1) {
    // Local restrict pointers: byte stores may alias anything, and without them the compiler
    // reloads every pointer per sample instead of vectorising.
    const float* __restrict values = field_.values.data();
    uint8_t* __restrict codes = codes_.data();
    for (size_t n = k0 * plane_, end = k1 * plane_; n < end; ++n) {
      float v = values[n];
      // NaN fails both comparisons and gets code 0.
      codes[n] = uint8_t((v == v ? kDefined : 0) | (v < iso ? kBelow : 0));
    }
  });
}

void Mesher::findCrossings(size_t row) {
  const int nx = dims_.x;
  const int j = int(row % size_t(dims_.y)), k = int(row / size_t(dims_.y));
  const uint8_t* c = codes_.data() + row * nx;
  uint8_t* m = edgeMasks_.data() + row * nx;
  // Separate loops per axis so each one vectorises.
  for (int i = 0; i + 1 < nx; ++i)
    m[i] = crosses(c[i], c[i + 1]);
  m[nx - 1] = 0;
  if (j + 1 < dims_.y) {
    const uint8_t* cy = c + nx;
    for (int i = 0; i < nx; ++i)
      m[i] = uint8_t(m[i] | crosses(c[i], cy[i]) << 1);
  }
  if (k + 1 < dims_.z) {
    const uint8_t* cz = c + plane_;
    for (int i = 0; i < nx; ++i)
      m[i] = uint8_t(m[i] | crosses(c[i], cz[i]) << 2);
  }
  uint32_t count = 0;
  for (int i = 0; i < nx; ++i)
    count += uint32_t(bitCount3(m[i]));
  RowSpan& span = spans_[row];
  span.vertices = count;
  if (count == 0)
    return;
  int first = 0, last = nx - 1;
  while (m[first] == 0)
    ++first;
  while (m[last] == 0)
    --last;
  span.first = first;
  span.last = last;
}

void Mesher::cubeSpan(size_t row, int& lo, int& hi) const {
  lo = 1;
  hi = 0;
  const int j = int(row % size_t(dims_.y)), k = int(row / size_t(dims_.y));
  if (j + 1 >= dims_.y || k + 1 >= dims_.z)
    return;
  // Cube i uses the crossings of nodes i and i + 1 in the four rows around it.
  const size_t rows[4] = {row, row + 1, row + dims_.y, row + dims_.y + 1};
  int first = std::numeric_limits<int>::max(), last = -1;
  for (size_t r : rows) {
    first = std::min(first, spans_[r].first);
    last = std::max(last, spans_[r].last);
  }
  if (last < 0)
    return;
  lo = std::max(0, first - 1);
  hi = std::min(dims_.x - 2, last);
}

inline uint64_t load8(const uint8_t* p) {
  uint64_t word;
  std::memcpy(&word, p, sizeof word);
  return word;
}

// Calls visit(i) for the cubes i in [lo, hi] of a cube row that have a crossing edge among the
// masks of nodes i and i + 1 in the row's four node rows, skipping eight empty cubes at a time.
// Cubes not visited have all those masks zero. `nx` is the row length.
template <typename Visit>
inline void forEachBusyCube(const uint8_t* const masks[4], int lo, int hi, int nx,
                            const Visit& visit) {
  int i = lo;
  while (i <= hi) {
    if (i + 9 <= nx) {
      uint64_t word =
          load8(masks[0] + i) | load8(masks[1] + i) | load8(masks[2] + i) | load8(masks[3] + i);
      uint8_t next = uint8_t(masks[0][i + 8] | masks[1][i + 8] | masks[2][i + 8] | masks[3][i + 8]);
      if (word == 0 && next == 0) {
        i += 8;
        continue;
      }
    }
    if ((masks[0][i] | masks[1][i] | masks[2][i] | masks[3][i] | masks[0][i + 1] | masks[1][i + 1] |
         masks[2][i + 1] | masks[3][i + 1]) != 0)
      visit(i);
    ++i;
  }
}

inline int cubeCase(const uint8_t* const rows[4], int i, bool& defined) {
  uint8_t all = kDefined;
  int index = 0;
  for (int corner = 0; corner < 8; ++corner) {
    uint8_t code = rows[corner >> 1][i + (corner & 1)];
    all &= code;
    index |= (code & kBelow) << corner;
  }
  defined = all != 0;
  return index;
}

void Mesher::countTriangles(size_t row) {
  int lo, hi;
  cubeSpan(row, lo, hi);
  const size_t nx = size_t(dims_.x);
  const size_t rowIds[4] = {row, row + 1, row + dims_.y, row + dims_.y + 1};
  const uint8_t* codes[4];
  const uint8_t* masks[4];
  for (int r = 0; r < 4; ++r) {
    codes[r] = codes_.data() + rowIds[r] * nx;
    masks[r] = edgeMasks_.data() + rowIds[r] * nx;
  }
  uint32_t count = 0;
  forEachBusyCube(masks, lo, hi, dims_.x, [&](int i) {
    bool defined;
    int index = cubeCase(codes, i, defined);
    if (defined)
      count += mc::kCaseTable.triangleCount[index];
  });
  spans_[row].triangles = count;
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
    float above = at[axis] + 1 < dims_[axis] ? field_.at(upper.x, upper.y, upper.z) : NAN;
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
  const RowSpan& span = spans_[row];
  if (span.vertices == 0)
    return;
  const int nx = dims_.x;
  const int j = int(row % size_t(dims_.y)), k = int(row / size_t(dims_.y));
  const size_t strides[3] = {1, size_t(nx), plane_};
  const uint8_t* m = edgeMasks_.data() + row * nx;
  const float* values = field_.values.data();
  const float iso = options_.isoValue;
  size_t vertex = vertexStart_[row];
  for (int i = span.first; i <= span.last; ++i) {
    if (m[i] == 0)
      continue;
    const size_t node = row * nx + size_t(i);
    const glm::vec3 origin = field_.grid.position(i, j, k);
    for (int axis = 0; axis < 3; ++axis) {
      if (!((m[i] >> axis) & 1))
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

void Mesher::writeTriangles(size_t row, IsoSurface& out) const {
  if (spans_[row].triangles == 0)
    return;
  int lo, hi;
  cubeSpan(row, lo, hi);
  const size_t nx = size_t(dims_.x);
  const size_t rowIds[4] = {row, row + 1, row + dims_.y, row + dims_.y + 1};
  const uint8_t* codes[4];
  const uint8_t* masks[4];
  // Vertex ids of each row's crossings before node `at[r]`; only busy cubes advance them, since
  // the cubes skipped between have no crossings.
  uint64_t cursor[4];
  int at[4];
  for (int r = 0; r < 4; ++r) {
    codes[r] = codes_.data() + rowIds[r] * nx;
    masks[r] = edgeMasks_.data() + rowIds[r] * nx;
    cursor[r] = vertexStart_[rowIds[r]]; // no row has a crossing before lo
    at[r] = lo;
  }
  uint32_t* index = out.mesh.indices.data() + 3 * triangleStart_[row];
  forEachBusyCube(masks, lo, hi, dims_.x, [&](int i) {
    for (int r = 0; r < 4; ++r) {
      for (; at[r] < i; ++at[r])
        cursor[r] += uint64_t(bitCount3(masks[r][at[r]]));
    }
    bool defined;
    int c = cubeCase(codes, i, defined);
    int count = defined ? mc::kCaseTable.triangleCount[c] : 0;
    if (count == 0)
      return;
    uint32_t ids[mc::kEdges];
    uint32_t edgeMask = mc::kCaseTable.edgeMask[c];
    for (int e = 0; e < mc::kEdges; ++e) {
      if (!((edgeMask >> e) & 1))
        continue;
      int corner = mc::kEdgeLowerCorner[e];
      int r = corner >> 1, offset = corner & 1, axis = mc::edgeAxis(e);
      uint64_t id = cursor[r];
      if (offset)
        id += uint64_t(bitCount3(masks[r][i]));
      id += uint64_t(bitCount3(uint8_t(masks[r][i + offset] & ((1 << axis) - 1))));
      ids[e] = uint32_t(id);
    }
    const int8_t* triangle = mc::kCaseTable.triangles[c].data();
    for (int s = 0; s < 3 * count; ++s)
      *index++ = ids[triangle[s]];
  });
}

IsoSurface Mesher::run() {
  classify();
  allocateHuge(edgeMasks_, field_.values.size(), uint8_t(0));
  spans_.assign(rowCount_, RowSpan{});
  parallelFor(rowCount_, 64, options_.threads, [&](size_t row) { findCrossings(row); });
  parallelFor(rowCount_, 64, options_.threads, [&](size_t row) { countTriangles(row); });

  vertexStart_.resize(rowCount_ + 1);
  triangleStart_.resize(rowCount_ + 1);
  vertexStart_[0] = triangleStart_[0] = 0;
  for (size_t r = 0; r < rowCount_; ++r) {
    vertexStart_[r + 1] = vertexStart_[r] + spans_[r].vertices;
    triangleStart_[r + 1] = triangleStart_[r] + spans_[r].triangles;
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
