// Dense signed distance field, CPU reference.
//
// Four stages, each linear in the grid size (tree queries only for nodes near the surface of
// meshes much finer than the grid, no brute-force queries):
//
// 1. Band. Every triangle visits the nodes in its bounding box grown by `bandVoxels` (and,
//    along each row, only those within that radius of its plane) and keeps, per node, the
//    smallest exact point-triangle distance and that triangle's index. A node whose true
//    distance is at most the band radius lies in the grown box of its nearest triangle, so every
//    such node is exact. Triangles are binned into z-slabs, so each thread writes only its own
//    slab and no locks are needed.
// 2. Propagation. Four raster passes carry nearest-triangle indices outwards, in the manner of
//    Danielsson's vector distance transform but with exact point-triangle distances: planes in
//    +z or -z order, rows in +y or -y order, and a forward and backward run along each row, so
//    a triangle can reach a node along any path monotone in y and z and free in x; such a path
//    follows the straight segment from the surface to the node within a voxel, and the segment
//    lies in the triangle's nearest region. Each node keeps the closest of the triangles its
//    neighbours offer (a new one must be closer by more than float rounding, kSdfKeep in
//    engine/shared/gs_shared.h). The stored
//    distance is always the exact distance to a real triangle, so it never falls below the
//    truth. Offers are screened per row into bit masks (SSE2 four, or AVX2 eight, nodes at a
//    time) and skipped when the triangle inequality (dist(q) - voxel >= dist(p)) or the
//    pass stamps prove they cannot win. The offers that survive are independent within a row
//    for the plane and row neighbours, and for the x neighbours wherever that neighbour has not
//    changed during the run, so their distances are evaluated four at a time with a branch-free
//    point-triangle distance; only offers behind a change in an x run are evaluated one by one.
//    This is the same computation as offering node by node, bit for bit. Planes run as a
//    wavefront over the threads.
// 3. Refinement. One triangle per node misses where the nearest triangle is nobody's
//    neighbour's: triangles smaller than a voxel, concave valleys. Nodes between the band and
//    `refineVoxels` walk greedily over the triangles sharing a vertex with their current one
//    (each such ring listed once, evaluated four at a time).
//    Where triangles are much smaller than a voxel (SdfNearField::TriangleTree, or Auto for such
//    meshes), stages 1 and 3 ask a bounding-box hierarchy instead (engine/triangle_tree.h): the
//    band marks the nodes near its boxes and queries each for its nearest triangle within the
//    band radius, and the refinement queries each node for a triangle nearer than its
//    propagated one, which makes it exact. A per-triangle box would visit tens of nodes for
//    each one near the surface, and a walk of 16 steps over tiny triangles goes nowhere.
// 4. Sign. For each axis and both directions along it, the signed crossings of rays through the
//    node lines with the mesh are counted: each triangle's projection is rasterised onto the
//    lines it covers, and +1 / -1 (by facing) is added to a per-line delta at the first node past
//    the crossing; a prefix sum gives the winding number seen from -infinity, and that minus the
//    line's total gives it from +infinity. Edge tests are evaluated in double with each edge's
//    endpoints in one canonical order, so the two triangles sharing an edge always agree and a
//    ray through an edge or vertex of a closed mesh is counted exactly once (a consistent
//    symbolic perturbation of the ray). The six directional votes (winding > 0 = inside) are
//    summed: 5 or 6 inside, 0 or 1 outside. A ray that leaves through a hole is wrong along part
//    of its line only, so one dissenting direction is outvoted; where two to four directions
//    dissent (near holes or open borders) the exact generalized winding number decides
//    (Jacobson et al. 2013, solid angles by Van Oosterom and Strackee 1983). A mesh whose every
//    edge has one triangle on each side, wound opposite ways (closed and consistently oriented,
//    as the built-in mannequin and the MakeHuman bodies are), has the same winding number along
//    every axis from either end, so there the x lines alone give the six votes' result.
//
// Error bound: every stored distance is the distance to a point of a real triangle (see
// PreparedTriangle), so no node is below the exact distance by more than float rounding, and
// nodes within bandVoxels of the surface are exact to float rounding (within refineVoxels with
// the triangle tree). Beyond that the excess
// is not bounded a priori; measured against exactUnsignedDistance on the MakeHuman bodies (128^3
// to 512^3) and a bumpy sphere, all but a few samples in 10^4 are within 0.1 voxel and the worst
// is about 0.1 voxel (female T-pose, 4000 to 20000 samples at 256^3 and 512^3: 100% within 0.1
// voxel, worst 0.061). The sign of
// every node of a closed, consistently oriented mesh is its exact winding-number parity; with
// holes it is the six-ray majority or the generalized winding number. SdfSign::ViewAxis counts
// the z lines only and takes both of their votes (see sdf.h).

#include "sdf.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <unordered_map>

#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define GS_SDF_AVX2 1 // eight-lane kernels, chosen at run time on CPUs that have AVX2
#include <immintrin.h>
#endif

#include "error.h"
#include "huge_pages.h"
#include "parallel.h"
#include "prepared_triangle.h"
#include "shared/gs_shared.h"
#include "triangle_distance.h"
#include "triangle_tree.h"

namespace gs {

namespace {

using Clock = std::chrono::steady_clock;

constexpr uint32_t kNoTriangle = std::numeric_limits<uint32_t>::max();
constexpr float kInfinity = std::numeric_limits<float>::infinity();
// The take margin (engine/shared/gs_shared.h), shared with the GPU path.
const float kKeep = shared::kSdfKeep;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string formatVec3(glm::vec3 v) {
  std::ostringstream out;
  out << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return out.str();
}

void validateMesh(const TriangleMesh& mesh) {
  if (mesh.indices.empty())
    throw InputError("sdf: the mesh has no triangles");
  if (mesh.indices.size() % 3 != 0)
    throw InputError("sdf: the mesh has " + std::to_string(mesh.indices.size()) +
                     " indices, which is not a multiple of 3");
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    glm::vec3 p = mesh.positions[v];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InputError("sdf: vertex " + std::to_string(v) + " has a non-finite position " +
                       formatVec3(p));
  }
  for (size_t i = 0; i < mesh.indices.size(); ++i)
    if (mesh.indices[i] >= mesh.positions.size())
      throw InputError("sdf: triangle " + std::to_string(i / 3) + " has index " +
                       std::to_string(mesh.indices[i]) + ", past the vertex count " +
                       std::to_string(mesh.positions.size()));
  if (mesh.triangleCount() >= size_t(kNoTriangle))
    throw InputError("sdf: the mesh has " + std::to_string(mesh.triangleCount()) +
                     " triangles, more than the limit " + std::to_string(kNoTriangle - 1));
}

void validateGrid(const GridSpec& grid) {
  glm::ivec3 n = grid.dims;
  if (n.x < 1 || n.y < 1 || n.z < 1)
    throw InputError("sdf: grid dims " + std::to_string(n.x) + "x" + std::to_string(n.y) + "x" +
                     std::to_string(n.z) + " must be at least 1 on every axis");
  if (!(grid.voxel > 0.0f) || !std::isfinite(grid.voxel))
    throw InputError("sdf: grid voxel " + std::to_string(grid.voxel) +
                     " m must be positive and finite");
  glm::vec3 o = grid.origin;
  if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.z))
    throw InputError("sdf: grid origin " + formatVec3(o) + " is not finite");
  if (grid.sampleCount() > (size_t(1) << 31))
    throw InputError("sdf: grid of " + std::to_string(grid.sampleCount()) +
                     " samples is more than the limit 2^31");
}

struct Triangle {
  glm::vec3 a, b, c;
};

// Spreads the low 10 bits of x to every third bit.
uint32_t spreadBits(uint32_t x) {
  x &= 0x3ffu;
  x = (x | (x << 16)) & 0x030000ffu;
  x = (x | (x << 8)) & 0x0300f00fu;
  x = (x | (x << 4)) & 0x030c30c3u;
  x = (x | (x << 2)) & 0x09249249u;
  return x;
}

// The mesh's triangles in Morton order of their centroids: neighbouring nodes ask for nearby
// triangles, so this keeps the triangles propagation touches together in cache, and runs of
// consecutive triangles are compact enough to box (engine/triangle_tree.h). Ties keep the mesh's
// order. order[t] is the mesh's index of triangle t. Arrays of a million triangles are tens of
// megabytes, so they go on huge pages (engine/huge_pages.h: fresh 4 KiB pages cost more here than
// sorting).
std::vector<Triangle> gatherTriangles(const TriangleMesh& mesh, std::vector<uint32_t>& order,
                                      unsigned threads) {
  size_t count = mesh.triangleCount();
  auto centroid = [&](size_t t) {
    const uint32_t* i = &mesh.indices[3 * t];
    return (mesh.positions[i[0]] + mesh.positions[i[1]] + mesh.positions[i[2]]) / 3.0f;
  };
  Bounds bounds;
  for (size_t t = 0; t < count; ++t)
    bounds.extend(centroid(t));
  glm::vec3 scale = 1023.0f / glm::max(bounds.extent(), glm::vec3(1e-30f));
  // (Morton key << 32) | triangle, sorted by the key's 30 bits in three stable 10-bit passes:
  // the order std::sort gives the pairs.
  std::vector<uint64_t> keys, sorted;
  resizeHuge(keys, count);
  resizeHuge(sorted, count);
  parallelFor(count, 1 << 14, threads, [&](size_t t) {
    glm::vec3 c = (centroid(t) - bounds.min) * scale;
    glm::uvec3 q = glm::uvec3(glm::clamp(c, glm::vec3(0.0f), glm::vec3(1023.0f)));
    uint64_t key = spreadBits(q.x) | (spreadBits(q.y) << 1) | (spreadBits(q.z) << 2);
    keys[t] = key << 32 | uint64_t(t);
  });
  for (int shift = 32; shift < 62; shift += 10) {
    std::vector<uint32_t> offsets(1025, 0);
    for (uint64_t k : keys)
      ++offsets[((k >> shift) & 1023u) + 1];
    for (size_t b = 1; b < offsets.size(); ++b)
      offsets[b] += offsets[b - 1];
    for (uint64_t k : keys)
      sorted[offsets[(k >> shift) & 1023u]++] = k;
    keys.swap(sorted);
  }
  std::vector<Triangle> tris;
  resizeHuge(tris, count);
  resizeHuge(order, count);
  parallelFor(count, 1 << 14, threads, [&](size_t t) {
    order[t] = uint32_t(keys[t]);
    const uint32_t* i = &mesh.indices[3 * size_t(order[t])];
    tris[t] = {mesh.positions[i[0]], mesh.positions[i[1]], mesh.positions[i[2]]};
  });
  return tris;
}

#if GS_SDF_AVX2
bool cpuHasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

#define GS_AVX2 __attribute__((target("avx2")))

GS_AVX2 inline __m256 dot3x8(__m256 ax, __m256 ay, __m256 az, __m256 bx, __m256 by, __m256 bz) {
  return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(ax, bx), _mm256_mul_ps(ay, by)),
                       _mm256_mul_ps(az, bz));
}

GS_AVX2 inline __m256 residual8(__m256 v, __m256 f, __m256 e) {
  return _mm256_sub_ps(v, _mm256_mul_ps(f, e));
}

// Squared distance from p to the segment from p - (px, py, pz) along e, with inv = 1 / |e|^2.
GS_AVX2 inline __m256 segment8(__m256 px, __m256 py, __m256 pz, __m256 ex, __m256 ey, __m256 ez,
                               __m256 inv) {
  __m256 f = _mm256_min_ps(
      _mm256_max_ps(_mm256_mul_ps(dot3x8(px, py, pz, ex, ey, ez), inv), _mm256_setzero_ps()),
      _mm256_set1_ps(1.0f));
  __m256 dx = residual8(px, f, ex), dy = residual8(py, f, ey), dz = residual8(pz, f, ez);
  return dot3x8(dx, dy, dz, dx, dy, dz);
}

// Eight lanes of triangleDistanceSquared4 in AVX: the same float operations in the same order
// (no fused multiply-add), so all three versions agree bit for bit. Lane l of x is point l; y
// and z are shared by the lanes. Only called when cpuHasAvx2().
GS_AVX2 inline __m256 triangleDistanceSquared8(__m256 x, float y, float z,
                                               const PreparedTriangle* const t[8]) {
  // r[row][c]: component c of that row for the eight lanes, lanes 0-3 in the low half.
  __m256 r[5][4];
  for (int row = 0; row < 5; ++row) {
    __m256 m[4];
    for (int l = 0; l < 4; ++l)
      m[l] = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(&t[l]->a.x + 4 * row)),
                                  _mm_load_ps(&t[l + 4]->a.x + 4 * row), 1);
    __m256 t0 = _mm256_unpacklo_ps(m[0], m[1]), t1 = _mm256_unpacklo_ps(m[2], m[3]);
    __m256 t2 = _mm256_unpackhi_ps(m[0], m[1]), t3 = _mm256_unpackhi_ps(m[2], m[3]);
    r[row][0] = _mm256_shuffle_ps(t0, t1, 0x44);
    r[row][1] = _mm256_shuffle_ps(t0, t1, 0xEE);
    r[row][2] = _mm256_shuffle_ps(t2, t3, 0x44);
    r[row][3] = _mm256_shuffle_ps(t2, t3, 0xEE);
  }
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  __m256 abx = r[1][0], aby = r[1][1], abz = r[1][2];
  __m256 acx = r[2][0], acy = r[2][1], acz = r[2][2];
  __m256 apx = _mm256_sub_ps(x, r[0][0]);
  __m256 apy = _mm256_sub_ps(_mm256_set1_ps(y), r[0][1]);
  __m256 apz = _mm256_sub_ps(_mm256_set1_ps(z), r[0][2]);
  __m256 s = _mm256_add_ps(dot3x8(apx, apy, apz, r[3][0], r[3][1], r[3][2]), r[3][3]);
  __m256 w = dot3x8(apx, apy, apz, r[4][0], r[4][1], r[4][2]);
  __m256 inside = _mm256_and_ps(
      _mm256_and_ps(_mm256_cmp_ps(s, zero, _CMP_GE_OS), _mm256_cmp_ps(w, zero, _CMP_GE_OS)),
      _mm256_cmp_ps(_mm256_add_ps(s, w), one, _CMP_LE_OS));
  __m256 qx = residual8(residual8(apx, s, abx), w, acx);
  __m256 qy = residual8(residual8(apy, s, aby), w, acy);
  __m256 qz = residual8(residual8(apz, s, abz), w, acz);
  __m256 plane = dot3x8(qx, qy, qz, qx, qy, qz);
  __m256 edge = segment8(apx, apy, apz, abx, aby, abz, r[0][3]);
  edge = _mm256_min_ps(edge, segment8(apx, apy, apz, acx, acy, acz, r[1][3]));
  __m256 bpx = _mm256_sub_ps(apx, abx), bpy = _mm256_sub_ps(apy, aby),
         bpz = _mm256_sub_ps(apz, abz);
  __m256 bcx = _mm256_sub_ps(acx, abx), bcy = _mm256_sub_ps(acy, aby),
         bcz = _mm256_sub_ps(acz, abz);
  edge = _mm256_min_ps(edge, segment8(bpx, bpy, bpz, bcx, bcy, bcz, r[2][3]));
  return _mm256_blendv_ps(edge, _mm256_min_ps(plane, edge), inside);
}
#endif

// Node coordinates use the same float expression as GridSpec::position, so the field agrees
// bit for bit with references evaluated at grid.position(i, j, k).
struct Lattice {
  int nx, ny, nz;
  glm::vec3 origin;
  float h;
  size_t count;
  float x(int i) const { return origin.x + h * float(i); }
  float y(int j) const { return origin.y + h * float(j); }
  float z(int k) const { return origin.z + h * float(k); }
  size_t index(int i, int j, int k) const {
    return size_t(i) + size_t(nx) * (size_t(j) + size_t(ny) * size_t(k));
  }
};

// Inclusive node ranges, empty when lo > hi on any axis. `beyond` marks a triangle whose grown
// box lies past the grid on some axis: its box is flattened onto the grid's boundary layer on
// that axis, so that a triangle outside the grid still seeds the propagation from the boundary
// nodes it faces.
struct NodeBox {
  glm::ivec3 lo, hi;
  bool beyond = false;
  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
};

NodeBox nodesNear(glm::vec3 boxMin, glm::vec3 boxMax, const Lattice& lat, float radius) {
  glm::vec3 lo = boxMin - radius, hi = boxMax + radius;
  glm::vec3 glo = glm::ceil((lo - lat.origin) / lat.h);
  glm::vec3 ghi = glm::floor((hi - lat.origin) / lat.h);
  glm::vec3 top(float(lat.nx - 1), float(lat.ny - 1), float(lat.nz - 1));
  NodeBox box;
  for (int a = 0; a < 3; ++a) {
    if (ghi[a] < 0.0f || glo[a] > top[a]) {
      box.beyond = true;
      glo[a] = ghi[a] = ghi[a] < 0.0f ? 0.0f : top[a];
    }
    // Clamp in float first so that boxes far outside the grid cannot overflow int.
    box.lo[a] = int(std::clamp(glo[a], 0.0f, top[a]));
    box.hi[a] = int(std::clamp(ghi[a], 0.0f, top[a]));
  }
  return box;
}

NodeBox nodesNear(const Triangle& t, const Lattice& lat, float radius) {
  return nodesNear(glm::min(t.a, glm::min(t.b, t.c)), glm::max(t.a, glm::max(t.b, t.c)), lat,
                   radius);
}

// Lists, for each slab of `slabSize` consecutive values along `axis`, the items whose inclusive
// range [lo, hi] on that axis overlaps it (a counting sort, so lists stay in item order).
struct SlabBins {
  std::vector<uint32_t> offsets; // slabs + 1
  std::vector<uint32_t> items;
};

template <typename RangeOf>
SlabBins binBySlab(size_t itemCount, int slabs, int slabSize, const RangeOf& rangeOf) {
  SlabBins bins;
  bins.offsets.assign(size_t(slabs) + 1, 0);
  for (size_t t = 0; t < itemCount; ++t) {
    auto [lo, hi] = rangeOf(t);
    if (lo > hi)
      continue;
    for (int s = lo / slabSize; s <= hi / slabSize; ++s)
      ++bins.offsets[size_t(s) + 1];
  }
  for (int s = 0; s < slabs; ++s)
    bins.offsets[size_t(s) + 1] += bins.offsets[size_t(s)];
  bins.items.resize(bins.offsets.back());
  std::vector<uint32_t> fill(bins.offsets.begin(), bins.offsets.end() - 1);
  for (size_t t = 0; t < itemCount; ++t) {
    auto [lo, hi] = rangeOf(t);
    if (lo > hi)
      continue;
    for (int s = lo / slabSize; s <= hi / slabSize; ++s)
      bins.items[fill[size_t(s)]++] = uint32_t(t);
  }
  return bins;
}

// Stage 1: writes distances into `dist` and triangle indices into `nearest` for the nodes near
// each triangle.
// Returns whether any node was written.
bool computeBand(const std::vector<Triangle>& tris, const std::vector<PreparedTriangle>& prepared,
                 const Lattice& lat, float radius, unsigned threads, float* dist,
                 uint32_t* nearest) {
  constexpr int kSlab = 4;
  int slabs = (lat.nz + kSlab - 1) / kSlab;
  std::vector<NodeBox> boxes(tris.size());
  for (size_t t = 0; t < tris.size(); ++t)
    boxes[t] = nodesNear(tris[t], lat, radius);
  SlabBins bins = binBySlab(tris.size(), slabs, kSlab, [&](size_t t) {
    const NodeBox& b = boxes[t];
    return b.empty() ? std::pair<int, int>(1, 0) : std::pair<int, int>(b.lo.z, b.hi.z);
  });
  float radius2 = radius * radius;
  std::atomic<bool> wroteAny{false};
  parallelFor(size_t(slabs), 1, threads, [&](size_t slab) {
    int kBegin = int(slab) * kSlab, kEnd = std::min(lat.nz, kBegin + kSlab);
    std::vector<uint32_t> slots(size_t(lat.nx) + 4);
    bool wrote = false;
    for (uint32_t b = bins.offsets[slab]; b < bins.offsets[slab + 1]; ++b) {
      uint32_t t = bins.items[b];
      const PreparedTriangle& tri = prepared[t];
      const PreparedTriangle* const corners[4] = {&tri, &tri, &tri, &tri};
      const NodeBox& box = boxes[t];
      // Nodes farther than the radius from the triangle's plane are left to propagation.
      glm::vec3 normal = glm::cross(tri.ab, tri.ac);
      float area2 = glm::length(normal);
      normal = area2 > 0.0f ? normal / area2 : glm::vec3(0.0f);
      for (int k = std::max(kBegin, box.lo.z); k < std::min(kEnd, box.hi.z + 1); ++k)
        for (int j = box.lo.y; j <= box.hi.y; ++j) {
          size_t row = lat.index(0, j, k);
          glm::vec3 p(0.0f, lat.y(j), lat.z(k));
          Points4 points;
          for (int l = 0; l < 4; ++l) {
            points.y[l] = p.y;
            points.z[l] = p.z;
          }
          // The plane distance is linear along the row: solve for the nodes within the
          // radius (widened by one node against rounding) instead of testing the whole box.
          int iBegin = box.lo.x, iEnd = box.hi.x;
          float slope = normal.x * lat.h;
          if (std::abs(slope) > 1e-6f * lat.h && !box.beyond) {
            float base = glm::dot(glm::vec3(lat.x(0), p.y, p.z) - tri.a, normal);
            float i0 = (-radius - base) / slope, i1 = (radius - base) / slope;
            if (i0 > i1)
              std::swap(i0, i1);
            float top = float(lat.nx);
            iBegin = std::max(iBegin, int(std::clamp(std::floor(i0), -1.0f, top)));
            iEnd = std::min(iEnd, int(std::clamp(std::ceil(i1), -1.0f, top)));
          }
          // List the nodes the plane test keeps, then evaluate them four at a time (each
          // node once, so the order does not matter).
          int listed = 0;
          for (int i = iBegin; i <= iEnd; ++i) {
            p.x = lat.x(i);
            float planeDistance = glm::dot(p - tri.a, normal);
            float plane2 = planeDistance * planeDistance;
            float current = dist[row + size_t(i)];
            if ((plane2 > radius2 && !box.beyond) || plane2 >= current * current)
              continue;
            slots[size_t(listed++)] = uint32_t(i);
          }
          if (listed == 0)
            continue;
          for (int pad = listed; pad % 4 != 0; ++pad)
            slots[size_t(pad)] = slots[size_t(listed - 1)];
          for (int g = 0; g < listed; g += 4) {
            for (int l = 0; l < 4; ++l)
              points.x[l] = lat.x(int(slots[size_t(g + l)]));
            float d2[4];
            triangleDistanceSquared4(points, corners, d2);
            for (int l = 0; l < std::min(4, listed - g); ++l) {
              size_t node = row + slots[size_t(g + l)];
              float current = dist[node];
              if (d2[l] < current * current) {
                dist[node] = std::sqrt(d2[l]);
                nearest[node] = t;
                wrote = true;
              }
            }
          }
        }
    }
    if (wrote)
      wroteAny.store(true, std::memory_order_relaxed);
  });
  return wroteAny.load();
}

// Stage 1 by nearest-triangle queries, for meshes whose triangles are much smaller than a voxel
// (SdfNearField::TriangleTree): there computeBand's per-triangle boxes overlap many times over
// and visiting them costs far more than finding each node's nearest triangle. Every node within
// the radius of a triangle lies in the grown box of the tree box of `markLevel` that holds the
// triangle, so marking those boxes' nodes and querying each marked node with the radius as bound
// gives every node within the radius its exact distance, as computeBand does. Triangles past the
// grid seed the boundary nodes they face as in computeBand (nodesNear flattens their boxes onto
// the boundary layer); those nodes ask for their nearest triangle without bound. Only the
// triangles of tree boxes that reach past the grid are looked at one by one.
// `marks` has a byte per node, all zero; it is left nonzero at the marked nodes.
bool computeBandByTree(const TriangleTree& tree, const std::vector<Triangle>& tris,
                       const Lattice& lat, float radius, unsigned threads, float* dist,
                       uint32_t* nearest, uint8_t* marks) {
  constexpr uint8_t kNear = 1, kBeyond = 2;
  struct MarkBox {
    NodeBox nodes;
    uint8_t mark;
  };
  std::vector<MarkBox> boxes;
  const int markLevel = std::min(1, tree.levelCount() - 1);
  for (size_t b = 0; b < tree.boxCount(markLevel); ++b) {
    NodeBox box = nodesNear(tree.boxMin(markLevel, b), tree.boxMax(markLevel, b), lat, radius);
    if (!box.beyond)
      boxes.push_back({box, kNear});
  }
  const glm::vec3 gridMin = lat.origin + radius;
  const glm::vec3 gridMax =
      glm::vec3(lat.x(lat.nx - 1), lat.y(lat.ny - 1), lat.z(lat.nz - 1)) - radius;
  for (size_t leaf = 0; leaf < tree.boxCount(0); ++leaf) {
    if (glm::all(glm::lessThanEqual(gridMin, tree.boxMin(0, leaf))) &&
        glm::all(glm::lessThanEqual(tree.boxMax(0, leaf), gridMax)))
      continue;
    for (size_t t = 4 * leaf; t < std::min(tris.size(), 4 * leaf + 4); ++t) {
      NodeBox box = nodesNear(tris[t], lat, radius);
      if (box.beyond)
        boxes.push_back({box, kBeyond});
    }
  }
  constexpr int kSlab = 4;
  int slabs = (lat.nz + kSlab - 1) / kSlab;
  SlabBins bins = binBySlab(boxes.size(), slabs, kSlab, [&](size_t b) {
    const NodeBox& box = boxes[b].nodes;
    return box.empty() ? std::pair<int, int>(1, 0) : std::pair<int, int>(box.lo.z, box.hi.z);
  });
  parallelFor(size_t(slabs), 1, threads, [&](size_t slab) {
    int kBegin = int(slab) * kSlab, kEnd = std::min(lat.nz, kBegin + kSlab);
    for (uint32_t b = bins.offsets[slab]; b < bins.offsets[slab + 1]; ++b) {
      const NodeBox& box = boxes[bins.items[b]].nodes;
      uint8_t mark = boxes[bins.items[b]].mark;
      for (int k = std::max(kBegin, box.lo.z); k < std::min(kEnd, box.hi.z + 1); ++k)
        for (int j = box.lo.y; j <= box.hi.y; ++j) {
          uint8_t* row = marks + lat.index(0, j, k);
          for (int i = box.lo.x; i <= box.hi.x; ++i)
            row[i] = std::max(row[i], mark);
        }
    }
  });
  const float radius2 = radius * radius;
  std::atomic<bool> wroteAny{false};
  parallelFor(size_t(lat.ny) * size_t(lat.nz), 16, threads, [&](size_t line) {
    int j = int(line % size_t(lat.ny)), k = int(line / size_t(lat.ny));
    size_t row = line * size_t(lat.nx);
    bool wrote = false;
    for (int i = 0; i < lat.nx; ++i) {
      uint8_t mark = marks[row + size_t(i)];
      if (mark == 0)
        continue;
      float d2 = 0.0f;
      uint32_t t = tree.nearest(glm::vec3(lat.x(i), lat.y(j), lat.z(k)),
                                mark == kBeyond ? kInfinity : radius2, d2);
      if (t == TriangleTree::kNone)
        continue;
      dist[row + size_t(i)] = std::sqrt(d2);
      nearest[row + size_t(i)] = t;
      wrote = true;
    }
    if (wrote)
      wroteAny.store(true, std::memory_order_relaxed);
  });
  return wroteAny.load();
}

// Offers node p its neighbour q's triangle. dist holds exact distances to the stored triangles,
// so dist(p, tri(q)) >= dist[q] - voxel and the evaluation is skipped when that cannot win.
// `changed` holds the pass in which each node's triangle last changed (0 for the band): when q
// has not changed since `offeredIn`, the pass that last offered q to p from the same side, p
// has already seen this triangle, and since dist[p] only decreases it cannot win now either.
struct Relaxer {
  float* dist;
  uint32_t* nearest;
  uint8_t* changed;
  const PreparedTriangle* tris;
  float h;
  uint8_t pass;
  bool wide = false; // eight-lane AVX2 kernels (cpuHasAvx2)

  // Candidate lists are padded to a whole number of kernel groups.
  int group() const { return wide ? 8 : 4; }

  // Returns whether p took q's triangle.
  bool operator()(size_t p, size_t q, glm::vec3 position, uint8_t offeredIn) const {
    if (changed[q] < offeredIn)
      return false;
    uint32_t t = nearest[q];
    if (t == nearest[p] || t == kNoTriangle)
      return false;
    float dp = dist[p];
    if (dist[q] - h >= dp)
      return false;
    float d2 = triangleDistanceSquared(position, tris[t]);
    if (d2 < dp * dp * kKeep) {
      dist[p] = std::sqrt(d2);
      nearest[p] = t;
      changed[p] = pass;
      return true;
    }
    return false;
  }

  // Gives p q's triangle if its squared distance d2 from p beats p's (by the kKeep margin).
  bool take(size_t p, size_t q, float d2) const {
    float dp = dist[p];
    if (d2 < dp * dp * kKeep) {
      dist[p] = std::sqrt(d2);
      nearest[p] = nearest[q];
      changed[p] = pass;
      return true;
    }
    return false;
  }

  // The same tests for a whole row p[i] <- q[i], branch-free and four at a time: most offers
  // fail them, and a mispredicted branch per offer would cost more than the test. Bit i % 64 of
  // need[i / 64] is set where node p + i should be offered q + i's triangle; the words are
  // written whole, with zeros past count. (An unset q has dist infinity, so the distance test
  // also rejects it.)
  void screen(size_t p, size_t q, int count, uint8_t offeredIn, uint64_t* need) const {
#if GS_SDF_AVX2
    if (wide)
      return screen8(p, q, count, offeredIn, need);
#endif
    const float* dp = dist + p;
    const float* dq = dist + q;
    const uint32_t* tp = nearest + p;
    const uint32_t* tq = nearest + q;
    const uint8_t* cq = changed + q;
    for (int word = 0; word * 64 < count; ++word) {
      int begin = word * 64, end = std::min(count, begin + 64);
      uint64_t bits = 0;
      int i = begin;
#if defined(__SSE2__)
      const __m128 hv = _mm_set1_ps(h);
      const __m128i since = _mm_set1_epi32(int(offeredIn) - 1), zero = _mm_setzero_si128();
      for (; i + 4 <= end; i += 4) {
        __m128 near = _mm_cmplt_ps(_mm_sub_ps(_mm_loadu_ps(dq + i), hv), _mm_loadu_ps(dp + i));
        __m128i same = _mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(tp + i)),
                                       _mm_loadu_si128(reinterpret_cast<const __m128i*>(tq + i)));
        int32_t stamps;
        std::memcpy(&stamps, cq + i, 4);
        __m128i c = _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(stamps), zero), zero);
        __m128i fresh = _mm_cmpgt_epi32(c, since);
        __m128 offer =
            _mm_and_ps(_mm_andnot_ps(_mm_castsi128_ps(same), near), _mm_castsi128_ps(fresh));
        bits |= uint64_t(_mm_movemask_ps(offer)) << (i - begin);
      }
#endif
      for (; i < end; ++i)
        bits |= uint64_t((cq[i] >= offeredIn) & (tq[i] != tp[i]) & (dq[i] - h < dp[i]))
                << (i - begin);
      need[word] = bits;
    }
  }

#if GS_SDF_AVX2
  // screen, eight nodes at a time.
  GS_AVX2 void screen8(size_t p, size_t q, int count, uint8_t offeredIn, uint64_t* need) const {
    const float* dp = dist + p;
    const float* dq = dist + q;
    const uint32_t* tp = nearest + p;
    const uint32_t* tq = nearest + q;
    const uint8_t* cq = changed + q;
    const __m256 hv = _mm256_set1_ps(h);
    const __m256i since = _mm256_set1_epi32(int(offeredIn) - 1);
    for (int word = 0; word * 64 < count; ++word) {
      int begin = word * 64, end = std::min(count, begin + 64);
      uint64_t bits = 0;
      int i = begin;
      for (; i + 8 <= end; i += 8) {
        __m256 near = _mm256_cmp_ps(_mm256_sub_ps(_mm256_loadu_ps(dq + i), hv),
                                    _mm256_loadu_ps(dp + i), _CMP_LT_OS);
        __m256i same =
            _mm256_cmpeq_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(tp + i)),
                               _mm256_loadu_si256(reinterpret_cast<const __m256i*>(tq + i)));
        __m256i fresh = _mm256_cmpgt_epi32(
            _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(cq + i))), since);
        __m256 offer = _mm256_and_ps(_mm256_andnot_ps(_mm256_castsi256_ps(same), near),
                                     _mm256_castsi256_ps(fresh));
        bits |= uint64_t(uint32_t(_mm256_movemask_ps(offer))) << (i - begin);
      }
      for (; i < end; ++i)
        bits |= uint64_t((cq[i] >= offeredIn) & (tq[i] != tp[i]) & (dq[i] - h < dp[i]))
                << (i - begin);
      need[word] = bits;
    }
  }
#endif
};

// Lists the i in [0, count) whose bit is set in need (Relaxer::screen), visiting set bits only
// (a branch per node would mispredict wherever offers are sparse), and pads the list to a
// multiple of `group` (4 or 8) by repeating its last entry. slots has room for count + 8.
// Returns the unpadded length.
inline int listScreened(const uint64_t* need, int count, int group, uint32_t* slots) {
  int listed = 0;
  for (int word = 0; word * 64 < count; ++word)
    for (uint64_t bits = need[word]; bits; bits &= bits - 1)
      slots[listed++] = uint32_t(word * 64 + __builtin_ctzll(bits));
  for (int pad = listed; listed > 0 && pad % group != 0; ++pad)
    slots[pad] = slots[listed - 1];
  return listed;
}

// The first set bit of need at or after `from`, or `count` if none.
inline int nextScreened(const uint64_t* need, int from, int count) {
  if (from >= count)
    return count;
  int word = from / 64;
  uint64_t bits = need[word] & (~uint64_t(0) << (from % 64));
  while (!bits) {
    if (++word * 64 >= count)
      return count;
    bits = need[word];
  }
  return word * 64 + __builtin_ctzll(bits);
}

// The last set bit of need at or before `from`, or -1 if none.
inline int previousScreened(const uint64_t* need, int from) {
  if (from < 0)
    return -1;
  int word = from / 64;
  uint64_t bits = need[word] & (~uint64_t(0) >> (63 - from % 64));
  while (!bits) {
    if (word == 0)
      return -1;
    bits = need[--word];
  }
  return word * 64 + 63 - __builtin_clzll(bits);
}

#if GS_SDF_AVX2
// distancesToListed, eight at a time: node x positions by the same float expression as
// Lattice::x, triangle indices gathered.
GS_AVX2 void distancesToListed8(const Relaxer& relax, size_t q, int xOffset, const uint32_t* slots,
                                int listed, const Lattice& lat, glm::vec3 position, float* d2) {
  const __m256 originX = _mm256_set1_ps(lat.origin.x), h = _mm256_set1_ps(lat.h);
  const __m256i offset = _mm256_set1_epi32(xOffset);
  const int* held = reinterpret_cast<const int*>(relax.nearest + q);
  alignas(32) uint32_t triangle[8];
  const PreparedTriangle* tri[8];
  for (int g = 0; g < listed; g += 8) {
    __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(slots + g));
    __m256 x =
        _mm256_add_ps(originX, _mm256_mul_ps(h, _mm256_cvtepi32_ps(_mm256_add_epi32(i, offset))));
    _mm256_store_si256(reinterpret_cast<__m256i*>(triangle), _mm256_i32gather_epi32(held, i, 4));
    for (int l = 0; l < 8; ++l)
      tri[l] = relax.tris + triangle[l];
    _mm256_storeu_ps(d2 + g, triangleDistanceSquared8(x, position.y, position.z, tri));
  }
}

// The takes of offerScreened, eight at a time: the listed nodes are distinct, so each take
// reads a distance no other take in the list writes, and comparing them all before storing
// any gives the same result as taking them one by one.
GS_AVX2 bool takeListed8(const Relaxer& relax, size_t p, size_t q, const uint32_t* slots,
                         int listed, const float* d2) {
  bool any = false;
  const float* dp = relax.dist + p;
  const __m256 keep = _mm256_set1_ps(kKeep);
  for (int g = 0; g < listed; g += 8) {
    __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(slots + g));
    __m256 current = _mm256_i32gather_ps(dp, i, 4);
    __m256 offered = _mm256_loadu_ps(d2 + g);
    unsigned wins =
        unsigned(_mm256_movemask_ps(_mm256_cmp_ps(
            offered, _mm256_mul_ps(_mm256_mul_ps(current, current), keep), _CMP_LT_OS))) &
        (0xFFu >> std::max(0, 8 - (listed - g)));
    if (!wins)
      continue;
    alignas(32) float root[8];
    _mm256_store_ps(root, _mm256_sqrt_ps(offered));
    for (; wins; wins &= wins - 1) {
      int l = __builtin_ctz(wins);
      size_t node = slots[g + l];
      relax.dist[p + node] = root[l];
      relax.nearest[p + node] = relax.nearest[q + node];
      relax.changed[p + node] = relax.pass;
    }
    any = true;
  }
  return any;
}
#endif

// d2[n] = squared distance from the node at x index slots[n] + xOffset of the row through
// `position` to the triangle held by node q + slots[n], a kernel group at a time.
inline void distancesToListed(const Relaxer& relax, size_t q, int xOffset, const uint32_t* slots,
                              int listed, const Lattice& lat, glm::vec3 position, float* d2) {
#if GS_SDF_AVX2
  if (relax.wide)
    return distancesToListed8(relax, q, xOffset, slots, listed, lat, position, d2);
#endif
  Points4 points;
  for (int l = 0; l < 4; ++l) {
    points.y[l] = position.y;
    points.z[l] = position.z;
  }
  const PreparedTriangle* tri[4];
  for (int g = 0; g < listed; g += 4) {
    for (int l = 0; l < 4; ++l) {
      uint32_t i = slots[g + l];
      points.x[l] = lat.x(int(i) + xOffset);
      tri[l] = relax.tris + relax.nearest[q + i];
    }
    triangleDistanceSquared4(points, tri, d2 + g);
  }
}

// Offers rows p[i] <- q[i] for i in [0, count) where the screen passed. The offers are
// independent (each node is offered one triangle), so their distances are evaluated four at a
// time; the same result as offering them one by one. Returns whether any node changed.
inline bool offerScreened(const Relaxer& relax, size_t p, size_t q, int count, const uint64_t* need,
                          const Lattice& lat, glm::vec3 position, uint32_t* slots, float* d2) {
  int listed = listScreened(need, count, relax.group(), slots);
  distancesToListed(relax, q, 0, slots, listed, lat, position, d2);
#if GS_SDF_AVX2
  if (relax.wide)
    return takeListed8(relax, p, q, slots, listed, d2);
#endif
  bool any = false;
  for (int n = 0; n < listed; ++n)
    any |= relax.take(p + slots[n], q + slots[n], d2[n]);
  return any;
}

// One raster pass of the propagation: planes in z order `zStep`, rows in y order `yStep`, and
// within each row a forward and a backward run along x. Row (j, k) first takes candidates from
// row (j, k - zStep), the previous plane, and row (j - yStep, k), the previous row; so a
// triangle can reach a node along any path that is monotone in y and z and free in x, which
// can follow the straight segment from a surface point to the node within a voxel. The four
// (yStep, zStep) quadrants together cover every direction.
//
// Rows of different planes are independent once their predecessors are done, so planes are
// handed out in order and each worker waits for the previous plane's row counter (a wavefront);
// a worker only waits on planes taken earlier by workers that are running, so it cannot
// deadlock whatever the thread count.
struct PassOffers {
  uint8_t plane, row, x; // the passes that last made the same offers (0 = none)
};

//
// rowChanged (line j + ny * k) holds the last pass that changed any node of the row: the pass
// stamps of a whole row at once, so that rows whose sources are quiet skip even the screens.
void sweepQuadrant(const Relaxer& relax, const Lattice& lat, int yStep, int zStep,
                   PassOffers offered, unsigned threads, uint8_t* rowChanged) {
  std::vector<std::atomic<int>> rowsDone(size_t(lat.nz));
  for (std::atomic<int>& done : rowsDone)
    done.store(0, std::memory_order_relaxed);
  std::atomic<int> nextPlane{0};
  parallelFor(threads, 1, threads, [&](size_t) {
    std::vector<uint64_t> needBuffer(size_t(lat.nx + 63) / 64, 0);
    std::vector<uint32_t> slots(size_t(lat.nx) + 8);
    std::vector<float> d2(size_t(lat.nx) + 8), fresh(size_t(lat.nx) + 8);
    for (;;) {
      int order = nextPlane.fetch_add(1, std::memory_order_relaxed);
      if (order >= lat.nz)
        break;
      int k = zStep > 0 ? order : lat.nz - 1 - order;
      for (int r = 0; r < lat.ny; ++r) {
        int j = yStep > 0 ? r : lat.ny - 1 - r;
        if (order > 0)
          while (rowsDone[size_t(order - 1)].load(std::memory_order_acquire) <= r)
            std::this_thread::yield();
        size_t row = lat.index(0, j, k);
        glm::vec3 p(0.0f, lat.y(j), lat.z(k));
        uint64_t* need = needBuffer.data();
        int nx = lat.nx;
        size_t line = size_t(j) + size_t(lat.ny) * size_t(k);
        bool any = false;
        if (order > 0 && rowChanged[line - size_t(zStep) * size_t(lat.ny)] >= offered.plane) {
          size_t below = lat.index(0, j, k - zStep);
          relax.screen(row, below, nx, offered.plane, need);
          any |= offerScreened(relax, row, below, nx, need, lat, p, slots.data(), d2.data());
        }
        if (r > 0 && rowChanged[line - size_t(yStep)] >= offered.row) {
          size_t before = lat.index(0, j - yStep, k);
          relax.screen(row, before, nx, offered.row, need);
          any |= offerScreened(relax, row, before, nx, need, lat, p, slots.data(), d2.data());
        }
        // The runs along x chain: node i's screen, taken before the run, stays valid unless
        // node i - 1 (or i + 1) changed during the run, in which case it is offered anyway.
        if (nx > 1 && (any || rowChanged[line] >= offered.x)) {
          // Most screened offers meet a neighbour that has not changed during the run (about
          // five in six, on the MakeHuman bodies), and for those the distance is what it was
          // before the run: so they are evaluated four at a time beforehand into `fresh`, and
          // only offers behind a change are evaluated in the run. Same result as the plain run.
          relax.screen(row + 1, row, nx - 1, offered.x, need);
          int listed = listScreened(need, nx - 1, relax.group(), slots.data());
          distancesToListed(relax, row, 1, slots.data(), listed, lat, p, d2.data());
          for (int n = 0; n < listed; ++n)
            fresh[slots[size_t(n)]] = d2[size_t(n)];
          bool previousChanged = false;
          for (int i = 1; i < nx; ++i) {
            if (!previousChanged) {
              // Bit i - 1 screens node i: jump to the next screened node.
              i = nextScreened(need, i - 1, nx - 1) + 1;
              if (i >= nx)
                break;
              previousChanged =
                  relax.take(row + size_t(i), row + size_t(i - 1), fresh[size_t(i - 1)]);
            } else {
              p.x = lat.x(i);
              previousChanged = relax(row + size_t(i), row + size_t(i - 1), p, offered.x);
            }
            any |= previousChanged;
          }
          relax.screen(row, row + 1, nx - 1, offered.x, need);
          listed = listScreened(need, nx - 1, relax.group(), slots.data());
          distancesToListed(relax, row + 1, 0, slots.data(), listed, lat, p, d2.data());
          for (int n = 0; n < listed; ++n)
            fresh[slots[size_t(n)]] = d2[size_t(n)];
          previousChanged = false;
          for (int i = nx - 2; i >= 0; --i) {
            if (!previousChanged) {
              i = previousScreened(need, i);
              if (i < 0)
                break;
              previousChanged = relax.take(row + size_t(i), row + size_t(i + 1), fresh[size_t(i)]);
            } else {
              p.x = lat.x(i);
              previousChanged = relax(row + size_t(i), row + size_t(i + 1), p, offered.x);
            }
            any |= previousChanged;
          }
        }
        if (any)
          rowChanged[line] = relax.pass;
        rowsDone[size_t(order)].store(r + 1, std::memory_order_release);
      }
    }
  });
}

// Triangles around each vertex, vertices welded by exact position (glTF meshes split vertices
// at UV and normal seams, which would otherwise cut the walk below).
struct VertexStars {
  std::vector<uint32_t> corners; // 3 welded vertex ids per triangle
  std::vector<uint32_t> offsets; // welded vertices + 1
  std::vector<uint32_t> triangles;
};

// Triangle t is the mesh's triangle order[t].
VertexStars buildVertexStars(const TriangleMesh& mesh, const std::vector<uint32_t>& order) {
  struct Hash {
    size_t operator()(const glm::vec3& v) const {
      uint32_t bits[3];
      std::memcpy(bits, &v, sizeof bits);
      return size_t(bits[0]) * 73856093u ^ size_t(bits[1]) * 19349663u ^
             size_t(bits[2]) * 83492791u;
    }
  };
  std::unordered_map<glm::vec3, uint32_t, Hash> welded;
  welded.reserve(mesh.positions.size());
  std::vector<uint32_t> weldedOf(mesh.positions.size());
  for (size_t v = 0; v < mesh.positions.size(); ++v)
    weldedOf[v] = welded.try_emplace(mesh.positions[v], uint32_t(welded.size())).first->second;
  VertexStars stars;
  stars.corners.resize(mesh.indices.size());
  stars.offsets.assign(welded.size() + 1, 0);
  for (size_t i = 0; i < mesh.indices.size(); ++i) {
    stars.corners[i] = weldedOf[mesh.indices[3 * size_t(order[i / 3]) + i % 3]];
    ++stars.offsets[stars.corners[i] + 1];
  }
  for (size_t v = 0; v < welded.size(); ++v)
    stars.offsets[v + 1] += stars.offsets[v];
  stars.triangles.resize(mesh.indices.size());
  std::vector<uint32_t> fill(stars.offsets.begin(), stars.offsets.end() - 1);
  for (size_t i = 0; i < mesh.indices.size(); ++i)
    stars.triangles[fill[stars.corners[i]]++] = uint32_t(i / 3);
  return stars;
}

// Whether every edge of the welded mesh has exactly one triangle on each side, the two wound
// opposite ways (closed, manifold at its edges, consistently oriented). Then the signed crossings
// of every line add up to zero and the winding number at a node is the same seen along any axis
// from either end, so one axis of the sign stage gives what all six votes give. Per vertex: the
// corners following it in its triangles must be those preceding it, each once.
bool closedAndOriented(const VertexStars& stars) {
  std::vector<uint32_t> next, prev;
  for (size_t v = 0; v + 1 < stars.offsets.size(); ++v) {
    next.clear();
    prev.clear();
    for (uint32_t s = stars.offsets[v]; s < stars.offsets[v + 1]; ++s) {
      const uint32_t* c = &stars.corners[3 * size_t(stars.triangles[s])];
      if (c[0] == c[1] || c[1] == c[2] || c[2] == c[0])
        return false; // welded to a sliver with a repeated corner
      int k = c[0] == v ? 0 : (c[1] == v ? 1 : 2);
      next.push_back(c[(k + 1) % 3]);
      prev.push_back(c[(k + 2) % 3]);
    }
    std::sort(next.begin(), next.end());
    std::sort(prev.begin(), prev.end());
    if (next != prev || std::adjacent_find(next.begin(), next.end()) != next.end())
      return false;
  }
  return true;
}

// The triangles sharing a vertex with each triangle, itself left out, each listed once in the
// order of the vertex stars (so a walk over them picks the same triangle as one over the stars),
// and each list padded to a multiple of four by repeating its last entry (a repeat never wins a
// strict comparison) so that it evaluates in whole SIMD groups.
struct TriangleRings {
  std::vector<uint32_t> offsets; // triangles + 1
  std::vector<uint32_t> triangles;
};

TriangleRings buildTriangleRings(const VertexStars& stars) {
  size_t count = stars.corners.size() / 3;
  TriangleRings rings;
  rings.offsets.assign(count + 1, 0);
  rings.triangles.reserve(count * 16);
  for (size_t t = 0; t < count; ++t) {
    size_t begin = rings.triangles.size();
    for (int c = 0; c < 3; ++c) {
      uint32_t v = stars.corners[3 * t + size_t(c)];
      for (uint32_t s = stars.offsets[v]; s < stars.offsets[v + 1]; ++s) {
        uint32_t candidate = stars.triangles[s];
        if (candidate != t && std::find(rings.triangles.begin() + std::ptrdiff_t(begin),
                                        rings.triangles.end(), candidate) == rings.triangles.end())
          rings.triangles.push_back(candidate);
      }
    }
    if (rings.triangles.size() == begin)
      rings.triangles.push_back(uint32_t(t)); // an isolated triangle: its own distance never wins
    while ((rings.triangles.size() - begin) % 4 != 0)
      rings.triangles.push_back(rings.triangles.back());
    rings.offsets[t + 1] = uint32_t(rings.triangles.size());
  }
  return rings;
}

// Propagation keeps one triangle per node, so where triangles are smaller than a voxel or the
// surface is concave, a node's nearest triangle may be nobody's neighbour's and the node keeps a
// near miss. Near the surface, where that happens, a greedy walk over the triangles sharing a
// vertex with the current one finds the local minimum, which on a smooth surface is the nearest.
void refineNearSurface(const std::vector<PreparedTriangle>& tris, const TriangleRings& rings,
                       const Lattice& lat, float exactBelow, float refineBelow, unsigned threads,
                       float* dist, uint32_t* nearest) {
  constexpr int kMaxSteps = 16;
  parallelFor(size_t(lat.ny) * size_t(lat.nz), 16, threads, [&](size_t line) {
    int j = int(line % size_t(lat.ny)), k = int(line / size_t(lat.ny));
    size_t row = line * size_t(lat.nx);
    Points4 points;
    for (int l = 0; l < 4; ++l) {
      points.y[l] = lat.y(j);
      points.z[l] = lat.z(k);
    }
    for (int i = 0; i < lat.nx; ++i) {
      float d = dist[row + size_t(i)];
      if (d <= exactBelow || d >= refineBelow)
        continue;
      for (int l = 0; l < 4; ++l)
        points.x[l] = lat.x(i);
      uint32_t t = nearest[row + size_t(i)];
      float best = d * d;
      for (int step = 0; step < kMaxSteps; ++step) {
        uint32_t next = t;
        const PreparedTriangle* candidate[4];
        float d2[4];
        for (uint32_t r = rings.offsets[t]; r < rings.offsets[t + 1]; r += 4) {
          for (int l = 0; l < 4; ++l)
            candidate[l] = &tris[rings.triangles[r + uint32_t(l)]];
          triangleDistanceSquared4(points, candidate, d2);
          for (int l = 0; l < 4; ++l)
            if (d2[l] < best * kKeep) {
              best = d2[l];
              next = rings.triangles[r + uint32_t(l)];
            }
        }
        if (next == t)
          break;
        t = next;
      }
      if (t != nearest[row + size_t(i)]) {
        dist[row + size_t(i)] = std::sqrt(best);
        nearest[row + size_t(i)] = t;
      }
    }
  });
}

// Stage 3 by nearest-triangle queries (SdfNearField::TriangleTree): each node between the band
// and refineBelow asks the tree for a triangle nearer than its propagated one, so these nodes
// become exact too.
void refineByTree(const TriangleTree& tree, const Lattice& lat, float exactBelow, float refineBelow,
                  unsigned threads, float* dist, uint32_t* nearest) {
  parallelFor(size_t(lat.ny) * size_t(lat.nz), 16, threads, [&](size_t line) {
    int j = int(line % size_t(lat.ny)), k = int(line / size_t(lat.ny));
    size_t row = line * size_t(lat.nx);
    for (int i = 0; i < lat.nx; ++i) {
      float d = dist[row + size_t(i)];
      if (d <= exactBelow || d >= refineBelow)
        continue;
      float d2 = 0.0f;
      uint32_t t = tree.nearest(glm::vec3(lat.x(i), lat.y(j), lat.z(k)), d * d * kKeep, d2);
      if (t != TriangleTree::kNone) {
        dist[row + size_t(i)] = std::sqrt(d2);
        nearest[row + size_t(i)] = t;
      }
    }
  });
}

// One row of the sign stage across lines running along y or z: winding[i] += crossings[i], then
// votes[i] gains one for "inside" seen from -infinity (winding > 0) and one seen from +infinity
// (winding - total > 0). For SdfSign::ViewAxis (kEitherWinding, one axis only) the votes are set,
// not added, and count "inside" for either orientation of the mesh: +1 per side whose winding is
// positive, +4 per side whose winding is negative, so 2 or 8 means both sides agree on inside.
// Restrict-qualified parameters, since byte pointers may alias anything and would otherwise keep
// the compiler from vectorising the loop.
template <bool kEitherWinding>
void accumulateVotes(int count, const int8_t* __restrict crossings,
                     const int32_t* __restrict totals, int* __restrict winding,
                     uint8_t* __restrict votes) {
  for (int i = 0; i < count; ++i) {
    int w = winding[i] + crossings[i];
    winding[i] = w;
    int fromAbove = w - totals[i];
    if constexpr (kEitherWinding)
      votes[i] = uint8_t((w > 0) + (fromAbove > 0) + 4 * ((w < 0) + (fromAbove < 0)));
    else
      votes[i] = uint8_t(votes[i] + (w > 0) + (fromAbove > 0));
  }
}

// Exact nearest triangle by brute force, for seeding grids that the band never reaches.
uint32_t nearestTriangle(const std::vector<PreparedTriangle>& tris, glm::vec3 p, float& distance) {
  float best = kInfinity;
  uint32_t bestIndex = 0;
  for (size_t t = 0; t < tris.size(); ++t) {
    float d2 = triangleDistanceSquared(p, tris[t]);
    if (d2 < best) {
      best = d2;
      bestIndex = uint32_t(t);
    }
  }
  distance = std::sqrt(best);
  return bestIndex;
}

// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom and Strackee 1983).
double solidAngle(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
  double numerator = glm::dot(a, glm::cross(b, c));
  double denominator =
      la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
  return 2.0 * std::atan2(numerator, denominator);
}

double windingNumberOf(const std::vector<Triangle>& tris, glm::vec3 p) {
  glm::dvec3 q(p);
  double sum = 0.0;
  for (const Triangle& t : tris)
    sum += solidAngle(glm::dvec3(t.a) - q, glm::dvec3(t.b) - q, glm::dvec3(t.c) - q);
  return sum / (4.0 * std::numbers::pi);
}

// Stage 3 helpers. Rays run along axis w; the other two axes u < v index the lines, line id
// iu + n_u * iv. v is z for x- and y-rays and y for z-rays, so that binning triangles by v gives
// each worker whole x-rows of the delta array.
struct RayAxes {
  int w, u, v;
  // +1 when (u, v, w) is a right-handed permutation of (x, y, z).
  double handedness() const { return (u + 1) % 3 == v ? 1.0 : -1.0; }
};

// The signed crossings of the lines along axis `w` with the mesh, as deltas at the first node
// past each crossing plus each line's total (crossings beyond either end included).
void scatterCrossings(const std::vector<Triangle>& tris, const Lattice& lat, RayAxes ax,
                      unsigned threads, uint8_t* delta, int32_t* lineTotal) {
  glm::ivec3 dims(lat.nx, lat.ny, lat.nz);
  int nu = dims[ax.u], nv = dims[ax.v], nw = dims[ax.w];
  glm::dvec3 origin(lat.origin);
  double h = lat.h;
  glm::ivec3 strides(1, lat.nx, lat.nx * lat.ny);
  size_t su = size_t(strides[ax.u]), sv = size_t(strides[ax.v]), sw = size_t(strides[ax.w]);
  // Bin by v so that each worker owns whole v-slabs of lines, hence of delta and lineTotal.
  constexpr int kSlab = 4;
  int slabs = (nv + kSlab - 1) / kSlab;
  auto vRange = [&](size_t t) {
    const Triangle& tri = tris[t];
    double lo = std::min({tri.a[ax.v], tri.b[ax.v], tri.c[ax.v]});
    double hi = std::max({tri.a[ax.v], tri.b[ax.v], tri.c[ax.v]});
    double glo = std::ceil((lo - origin[ax.v]) / h), ghi = std::floor((hi - origin[ax.v]) / h);
    int vlo = int(std::clamp(glo, 0.0, double(nv))), vhi = int(std::clamp(ghi, -1.0, nv - 1.0));
    return std::pair<int, int>(vlo, vhi);
  };
  SlabBins bins = binBySlab(tris.size(), slabs, kSlab, vRange);
  parallelFor(size_t(slabs), 1, threads, [&](size_t slab) {
    int vBegin = int(slab) * kSlab, vEnd = std::min(nv, vBegin + kSlab);
    for (uint32_t b = bins.offsets[slab]; b < bins.offsets[slab + 1]; ++b) {
      const Triangle& tri = tris[bins.items[b]];
      glm::dvec3 corner[3] = {glm::dvec3(tri.a), glm::dvec3(tri.b), glm::dvec3(tri.c)};
      glm::dvec2 q[3];
      double wv[3];
      for (int c = 0; c < 3; ++c) {
        q[c] = {(corner[c][ax.u] - origin[ax.u]) / h, (corner[c][ax.v] - origin[ax.v]) / h};
        wv[c] = (corner[c][ax.w] - origin[ax.w]) / h;
      }
      // Twice the signed projected area; > 0 means counter-clockwise in (u, v). Times the
      // handedness, > 0 means the outward normal points along +w, so a ray moving along +w
      // leaves the solid here.
      double area = (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[1].y - q[0].y) * (q[2].x - q[0].x);
      if (area == 0.0)
        continue;
      int crossing = area * ax.handedness() > 0.0 ? -1 : 1;
      double sense = area > 0.0 ? 1.0 : -1.0;
      double ulo = std::min({q[0].x, q[1].x, q[2].x}), uhi = std::max({q[0].x, q[1].x, q[2].x});
      double vlo = std::min({q[0].y, q[1].y, q[2].y}), vhi = std::max({q[0].y, q[1].y, q[2].y});
      int iu0 = int(std::clamp(std::ceil(ulo), 0.0, double(nu)));
      int iu1 = int(std::clamp(std::floor(uhi), -1.0, nu - 1.0));
      int iv0 = std::max(vBegin, int(std::clamp(std::ceil(vlo), 0.0, double(nv))));
      int iv1 = std::min(vEnd - 1, int(std::clamp(std::floor(vhi), -1.0, nv - 1.0)));
      for (int iv = iv0; iv <= iv1; ++iv)
        for (int iu = iu0; iu <= iu1; ++iu) {
          glm::dvec2 p(iu, iv);
          double e[3];
          bool inside = true;
          for (int c = 0; c < 3 && inside; ++c) {
            // Edge from corner c+1 to corner c+2, opposite corner c; e[c] is the barycentric
            // weight of corner c (times area). Evaluate with the endpoints in lexicographic
            // order so that both triangles sharing the edge compute the same number.
            glm::dvec2 s = q[(c + 1) % 3], t = q[(c + 2) % 3];
            bool flip = t.x < s.x || (t.x == s.x && t.y < s.y);
            if (flip)
              std::swap(s, t);
            double f = (t.x - s.x) * (p.y - s.y) - (t.y - s.y) * (p.x - s.x);
            double oriented = flip ? -f : f; // edge function in this triangle's own order
            e[c] = oriented;
            // A point on the edge's line counts as left of the canonical direction, the same
            // for every triangle: the fixed symbolic perturbation (-eps^2, eps) of the ray, so
            // exactly one of the triangles around an edge or vertex claims it.
            bool triangleIsLeft = (sense > 0.0) != flip;
            inside = f != 0.0 ? oriented * sense > 0.0 : triangleIsLeft;
          }
          if (!inside)
            continue;
          double sum = e[0] + e[1] + e[2];
          double wHit = (e[0] * wv[0] + e[1] * wv[1] + e[2] * wv[2]) / sum;
          size_t line = size_t(iu) * su + size_t(iv) * sv;
          size_t lineId = size_t(iu) + size_t(nu) * size_t(iv);
          lineTotal[lineId] += crossing;
          double first = std::floor(wHit) + 1.0;
          if (first >= double(nw))
            continue;
          int node = first < 0.0 ? 0 : int(first);
          // Bytes hold int8 deltas, wrapping modulo 256 like the int8 they are read back as.
          delta[line + size_t(node) * sw] = uint8_t(delta[line + size_t(node) * sw] + crossing);
        }
    }
  });
}

// memset(bytes, 0, count) split over threads.
void clearBytes(uint8_t* bytes, size_t count, unsigned threads) {
  parallelForChunks(count, size_t(4) << 20, threads,
                    [&](size_t begin, size_t end) { std::memset(bytes + begin, 0, end - begin); });
}

// Whether stages 1 and 3 use the triangle tree. computeBand costs the nodes in its triangles'
// grown boxes, which overlap more the smaller the triangles are next to a voxel; the tree costs
// about a hundred distance evaluations per node near the surface whatever the triangles' size.
// Measured on 2 cores (both modes, whole field): the MakeHuman female at a mean triangle side of
// 0.29 voxel 43 ms by boxes, 37 by the tree; the mannequin at 0.39 voxel 134 against 141; the
// female at 0.59 voxel 80 against 104; a 1.13 M-triangle skirt at 0.26 voxel 2.1 s against 1.6 s
// and at 0.06 voxel 1.2 s against 0.36 s.
bool useTriangleTree(SdfNearField choice, const std::vector<Triangle>& tris, const Lattice& lat) {
  if (choice != SdfNearField::Auto)
    return choice == SdfNearField::TriangleTree;
  double side = 0.0;
  for (const Triangle& t : tris) {
    glm::vec3 extent = glm::max(t.a, glm::max(t.b, t.c)) - glm::min(t.a, glm::min(t.b, t.c));
    side += double(std::max({extent.x, extent.y, extent.z}));
  }
  return side / double(tris.size()) < 0.35 * double(lat.h);
}

} // namespace

bool sdfWideKernelsAvailable() {
#if GS_SDF_AVX2
  return cpuHasAvx2();
#else
  return false;
#endif
}

ScalarField computeSdfCpu(const TriangleMesh& mesh, const GridSpec& grid, const SdfOptions& options,
                          SdfTimings* timings) {
  Clock::time_point start = Clock::now();
  validateMesh(mesh);
  validateGrid(grid);
  if (!(options.bandVoxels >= 1.0f) || !std::isfinite(options.bandVoxels))
    throw InputError("sdf: bandVoxels " + std::to_string(options.bandVoxels) +
                     " must be at least 1");
  auto report = [&](float fraction) {
    if (options.progress)
      options.progress(fraction);
  };
  report(0.0f);
  unsigned threads = options.threads ? options.threads : defaultThreadCount();
  Lattice lat{grid.dims.x, grid.dims.y, grid.dims.z, grid.origin, grid.voxel, grid.sampleCount()};
  std::vector<uint32_t> order;
  std::vector<Triangle> tris = gatherTriangles(mesh, order, threads);
  std::vector<PreparedTriangle> prepared;
  resizeHuge(prepared, tris.size());
  parallelFor(tris.size(), 4096, threads,
              [&](size_t t) { prepared[t] = prepareTriangle(tris[t].a, tris[t].b, tris[t].c); });

  ScalarField field;
  field.grid = grid;
  allocateHuge(field.values, lat.count, kInfinity, threads);
  float* dist = field.values.data();
  std::vector<uint32_t> nearest;
  allocateHuge(nearest, lat.count, kNoTriangle, threads);
  std::vector<uint8_t> changed;
  allocateHuge(changed, lat.count, uint8_t(0), threads);

  const bool byTree = useTriangleTree(options.nearField, tris, lat);
  std::optional<TriangleTree> tree;
  bool seeded = false;
  if (byTree) {
    tree.emplace(prepared, threads);
    seeded = computeBandByTree(*tree, tris, lat, options.bandVoxels * lat.h, threads, dist,
                               nearest.data(), changed.data());
    clearBytes(changed.data(), lat.count, threads);
  } else {
    seeded =
        computeBand(tris, prepared, lat, options.bandVoxels * lat.h, threads, dist, nearest.data());
  }
  double bandMs = millisecondsSince(start);
  report(0.2f);

  Clock::time_point propagateStart = Clock::now();
  // A grid that no triangle comes near gets a seed at its centre and corners.
  if (!seeded) {
    for (int c = 0; c < 9; ++c) {
      glm::ivec3 n = c == 8 ? grid.dims / 2
                            : glm::ivec3((c & 1) ? lat.nx - 1 : 0, (c & 2) ? lat.ny - 1 : 0,
                                         (c & 4) ? lat.nz - 1 : 0);
      float d = 0.0f;
      size_t index = lat.index(n.x, n.y, n.z);
      nearest[index] = nearestTriangle(prepared, grid.position(n.x, n.y, n.z), d);
      dist[index] = d;
    }
  }
  int rounds = std::clamp(options.propagationRounds, 1, 63);
  std::vector<uint8_t> rowChanged(size_t(lat.ny) * size_t(lat.nz), 0);
  Relaxer relax{dist, nearest.data(), changed.data(), prepared.data(), lat.h, 0};
#if GS_SDF_AVX2
  relax.wide = cpuHasAvx2() && !options.portableKernels;
#endif
  for (int r = 0; r < rounds; ++r) {
    for (int quadrant = 0; quadrant < 4; ++quadrant) {
      // Passes are numbered from 1. The plane offer (from k - zStep) repeats the one made by
      // the quadrant with the other yStep; the row offer the one with the other zStep.
      int pass = 4 * r + quadrant + 1;
      auto earlier = [&](int otherQuadrant) {
        int p =
            otherQuadrant < quadrant ? 4 * r + otherQuadrant + 1 : 4 * (r - 1) + otherQuadrant + 1;
        return uint8_t(std::max(p, 0));
      };
      PassOffers offered{earlier(quadrant ^ 1), earlier(quadrant ^ 2), uint8_t(pass - 1)};
      relax.pass = uint8_t(pass);
      sweepQuadrant(relax, lat, (quadrant & 1) ? -1 : 1, (quadrant & 2) ? -1 : 1, offered, threads,
                    rowChanged.data());
    }
    report(0.2f + 0.5f * float(r + 1) / float(rounds));
  }
  // The vertex stars serve the refinement's walk and the test for a closed, oriented mesh.
  const bool viewAxis = options.sign == SdfSign::ViewAxis;
  VertexStars stars;
  if (!byTree || !viewAxis)
    stars = buildVertexStars(mesh, order);
  if (options.refineVoxels > options.bandVoxels) {
    if (byTree) {
      refineByTree(*tree, lat, options.bandVoxels * lat.h, options.refineVoxels * lat.h, threads,
                   dist, nearest.data());
    } else {
      TriangleRings rings = buildTriangleRings(stars);
      refineNearSurface(prepared, rings, lat, options.bandVoxels * lat.h,
                        options.refineVoxels * lat.h, threads, dist, nearest.data());
    }
  }
  double propagateMs = millisecondsSince(propagateStart);

  // The sign stage reuses the propagation's buffers (fresh pages cost more than filling old
  // ones): the triangle indices' bytes hold the per-node crossing deltas, and the pass stamps
  // become the vote counts.
  Clock::time_point signStart = Clock::now();
  // SdfSign::ViewAxis votes along z only: its two votes (from -infinity and from +infinity) must
  // both say inside, with the same orientation. A closed, consistently oriented mesh needs the x
  // lines only (their prefix sums run along memory): their two votes agree, and equal the other
  // axes'.
  const bool oneAxis = !viewAxis && closedAndOriented(stars);
  const int firstAxis = viewAxis ? 2 : 0, endAxis = viewAxis || !oneAxis ? 3 : 1;
  uint8_t* delta = reinterpret_cast<uint8_t*>(nearest.data());
  uint8_t* votes = changed.data();
  clearBytes(votes, lat.count, threads);
  glm::ivec3 dims = grid.dims;
  for (int w = firstAxis; w < endAxis; ++w) {
    RayAxes ax{w, w == 0 ? 1 : 0, w == 2 ? 1 : 2};
    int nu = dims[ax.u], nv = dims[ax.v], nw = dims[ax.w];
    clearBytes(delta, lat.count, threads);
    std::vector<int32_t> lineTotal(size_t(nu) * size_t(nv), 0);
    scatterCrossings(tris, lat, ax, threads, delta, lineTotal.data());
    // Prefix sums along w. For w = x, whole lines are contiguous; otherwise walk x-rows.
    if (w == 0) {
      parallelFor(size_t(lat.ny) * size_t(lat.nz), 64, threads, [&](size_t line) {
        // line = j + ny * k; lines here are indexed by (u, v) = (y, z).
        size_t row = line * size_t(lat.nx);
        int total = lineTotal[line];
        int winding = 0;
        for (int i = 0; i < lat.nx; ++i) {
          winding += int8_t(delta[row + size_t(i)]);
          votes[row + size_t(i)] =
              uint8_t(votes[row + size_t(i)] + (winding > 0) + (winding - total > 0));
        }
      });
    } else {
      // w = y: (u, v) = (x, z); w = z: (u, v) = (x, y). Parallel over v, walking x-rows.
      int outer = nv;
      parallelFor(size_t(outer), 1, threads, [&](size_t o) {
        std::vector<int> winding(size_t(lat.nx), 0);
        for (int s = 0; s < nw; ++s) {
          size_t row = w == 1 ? lat.index(0, s, int(o)) : lat.index(0, int(o), s);
          const int8_t* crossings = reinterpret_cast<const int8_t*>(delta + row);
          const int32_t* totals = lineTotal.data() + size_t(nu) * o;
          if (viewAxis)
            accumulateVotes<true>(lat.nx, crossings, totals, winding.data(), votes + row);
          else
            accumulateVotes<false>(lat.nx, crossings, totals, winding.data(), votes + row);
        }
      });
    }
    report(0.7f + 0.3f * float(w - firstAxis + 1) / float(endAxis - firstAxis + 1));
  }
  nearest.clear();
  nearest.shrink_to_fit();
  // Finalise: majority where at least five of six directions agree, the exact winding number
  // where two or more dissent (both votes of the one axis, for a closed oriented mesh).
  parallelFor(size_t(lat.ny) * size_t(lat.nz), 16, threads, [&](size_t line) {
    int j = int(line % size_t(lat.ny)), k = int(line / size_t(lat.ny));
    size_t row = line * size_t(lat.nx);
    for (int i = 0; i < lat.nx; ++i) {
      uint8_t v = votes[row + size_t(i)];
      bool inside = viewAxis ? v == 2 || v == 8 : oneAxis ? v == 2 : v >= 5;
      if (!viewAxis && !oneAxis && v >= 2 && v <= 4)
        inside = windingNumberOf(tris, grid.position(i, j, k)) > 0.5;
      if (inside)
        dist[row + size_t(i)] = -dist[row + size_t(i)];
    }
  });
  double signMs = millisecondsSince(signStart);
  report(1.0f);
  if (timings) {
    timings->bandMs = bandMs;
    timings->propagateMs = propagateMs;
    timings->signMs = signMs;
    timings->totalMs = millisecondsSince(start);
    timings->nearField = byTree ? SdfNearField::TriangleTree : SdfNearField::TriangleBoxes;
  }
  return field;
}

float exactUnsignedDistance(const TriangleMesh& mesh, glm::vec3 p) {
  float best = kInfinity;
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    float d2 = shared::pointTriangleDistanceSquared(p, mesh.positions[mesh.indices[t]],
                                                    mesh.positions[mesh.indices[t + 1]],
                                                    mesh.positions[mesh.indices[t + 2]]);
    best = std::min(best, d2);
  }
  return std::sqrt(best);
}

float windingNumber(const TriangleMesh& mesh, glm::vec3 p) {
  glm::dvec3 q(p);
  double sum = 0.0;
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
    sum += solidAngle(glm::dvec3(mesh.positions[mesh.indices[t]]) - q,
                      glm::dvec3(mesh.positions[mesh.indices[t + 1]]) - q,
                      glm::dvec3(mesh.positions[mesh.indices[t + 2]]) - q);
  return float(sum / (4.0 * std::numbers::pi));
}

} // namespace gs
