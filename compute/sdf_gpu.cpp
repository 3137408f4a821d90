// GPU signed distance field: exact narrow band, closest-triangle propagation along grid lines,
// and a sign from per-axis ray-crossing winding numbers with a generalized-winding-number
// fallback.
//
// 1. Band (sdf_band.comp). Every triangle is scattered over the nodes of the bricks (4^3 nodes)
//    of its bounding box grown by bandVoxels whose centre lies within bandVoxels + the brick's
//    half diagonal of the triangle (culled here on the CPU, exact test). Each node keeps
//    min over those triangles of (squared distance, id) with a 64-bit atomicMin, so a node whose
//    true distance d is <= bandVoxels gets exactly its nearest triangle: the true nearest one's
//    brick list contains the node's brick because |centre - node| <= half diagonal.
// 2. Propagation: closest-feature propagation in the manner of Danielsson's vector sweeps
//    (Danielsson 1980, "Euclidean distance mapping"), carrying triangle ids instead of vectors
//    and always comparing exact point-triangle distances.
//    a. Line sweeps (sdf_propagate.comp): lines along x, then y, then z, each swept forward and
//       backward; a node adopts the triangle carried from its predecessor when it is closer
//       (here and below by more than float rounding: sdfCloser in engine/shared/gs_shared.h,
//       the CPU reference's rule).
//       One dispatch per axis and round, 512^2 independent lines at 512^3. Candidates move only
//       along axes, so a diagonal direction needs several rounds.
//    b. Plane sweeps (sdf_propagate_plane.comp): planes along +-x, +-y, +-z; each node tests the
//       triangles of its 3x3 neighbours in the previous plane, so candidates travel in a
//       45-degree pyramid per sweep and the six pyramids cover every direction. One dispatch per
//       plane (a wavefront), 8 nodes per thread. Each node stamps the sweep that last changed it,
//       so a later sweep skips a neighbour whose triangle an earlier sweep already offered (from
//       the third sweep on, 20-60% fewer distance evaluations); each node lists its remaining
//       candidates and evaluates them in one loop, so that on lavapipe (which runs every side of
//       a branch under a lane mask, but leaves a loop when no lane is left) eight lanes pay for
//       their longest list, not for nine candidates each. Triangles are read from a texel buffer
//       in the CPU reference's prepared form (engine/prepared_triangle.h): lavapipe runs a
//       storage-buffer load lane by lane and component by component, a texel fetch as one gather.
//       Measured with callgrind at 124x128x53 on the female T-pose body: 3.68 G instructions for
//       the whole field against 9.52 G before these changes (one line round and the plain
//       nine-candidate sweep).
//       The x sweeps run on an x-major copy of the state (sdf_transpose.comp; whole x-planes
//       contiguous, as z-planes are in the z-slab layout): there the lanes of an x-plane were a
//       whole x-row apart and the x sweeps took half of the propagation on lavapipe. With no line
//       round before them, the clear and the band write that copy directly, so one copy back
//       after the -x sweep is all it costs. Same operations in the same order: same field.
//    c. Opt-in (SdfGpuOptions::upsample, walkSteps): the new nodes of each finer sub-grid test
//       the triangles of their coarse cell's corners (sdf_upsample.comp), and after propagation
//       each node walks greedily over the triangles around the vertex of its triangle nearest to
//       it while one is closer (sdf_walk.comp; the idea of the CPU reference's refinement, with
//       corners welded by exact position). Both are one dispatch, per node, no chains; they only
//       ever replace a node's triangle by a closer one, so the bound below still holds.
//    d. Opt-in (SdfGpuOptions::jumpFlood), in place of a-c: jump flooding (Rong and Tan 2006,
//       sdf_jump.comp) on the full grid, each node testing the triangles of its 26 neighbours at
//       jumps of half the longest side halving down to 1, then jumpExtraPasses passes at 1
//       ("JFA+1"). One dispatch per pass (log2 n + 1: 10 at 512^3) over the whole grid, ping-pong
//       between two state buffers (deterministic), no CPU work lists: the shape for a real GPU.
//       Candidates are culled by the triangle's bounding sphere before the exact distance. Same
//       bound as below. Measured on lavapipe (loaded 2-core machine, female T-pose body at
//       124x128x53): 100% of 4000 samples within 0.1 voxel, max 0.068, but 14-17 s against 1.7 s
//       for the default: while the jumps are long nearly all 26 candidates differ and need a
//       distance evaluation (a line step of the sweeps tests one). Coarse-to-fine variants (jump
//       flooding on every 2nd node, then 1-3 one-node passes on the full grid, or line rounds, or
//       the vertex-star walk) were 5-10x cheaper but left 0.6-4.6% of nodes over 0.1 voxel (max
//       0.17-0.62): near the surface the nearest triangles' regions are thinner than the coarse
//       spacing, and one-node passes carry them outwards one node per pass. Coarse line sweeps plus
//       one-node passes without the plane sweeps left coarse nodes 1.6 voxels off far from the
//       surface.
//    The default schedule is one plane round on the full grid (SdfGpuOptions says why no line
//    round and no coarse level).
//    Error bound: the stored value is always the exact distance to some real triangle, so it is
//    never below the true distance (float rounding aside); it exceeds it only where the true
//    nearest triangle's Voronoi region reaches the node along no chain of neighbours that all
//    prefer it, i.e. thin wedges near medial-axis ridges. Not proven tight; measured against
//    brute force: 0 of >= 1000 samples over 0.1 voxel (max 0.06 voxel) on spheres of 1280 and
//    81920 triangles at 64^3-128^3; the tests require 99.9% within 0.1 voxel and all within 0.5.
//    Line sweeps alone (4 rounds) measured max 0.3 voxel but 2-4% of nodes over 0.1 voxel on the
//    81920-triangle sphere.
// 3. Sign (sdf_crossings.comp, sdf_winding.comp, sdf_finalize.comp, sdf_fallback.comp). Along every
//    grid line of each axis (shifted by a tiny fixed fraction of a voxel so no ray meets a vertex
//    placed on a grid line), each triangle crossing adds +1 (entering) or -1 at the first node past
//    it; a prefix sum per line is the winding number along that axis. The three axes vote; nodes
//    with split votes (a ray through a hole, or a node within float rounding of the surface) are
//    listed and get the generalized winding number (Jacobson et al. 2013) over all triangles,
//    > 0.5 meaning inside, summed in chunks on the GPU and applied on the host. Beyond 65536
//    such nodes the rest keep the majority vote (SdfGpuTimings::fallbackNodes reports the count).
//
// Intermediate data stays on the device; one command buffer runs all stages; only the field is
// read back. The field is split into z-slabs to fit maxStorageBufferRange (sdf_shared.h).
#include "sdf_gpu.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstddef>

#include "error.h"
#include "prepared_triangle.h"
#include "shaders/sdf_shared.h"
#include "shared/gs_shared.h"

#include "sdf_band.spv.h"
#include "sdf_clear.spv.h"
#include "sdf_crossings.spv.h"
#include "sdf_fallback.spv.h"
#include "sdf_finalize.spv.h"
#include "sdf_jump.spv.h"
#include "sdf_propagate.spv.h"
#include "sdf_propagate_plane.spv.h"
#include "sdf_transpose.spv.h"
#include "sdf_upsample.spv.h"
#include "sdf_walk.spv.h"
#include "sdf_winding.spv.h"

namespace gs::gpu {

static_assert(sizeof(SdfPush) == 64);
static_assert(offsetof(SdfPush, originVoxel) == 0 && offsetof(SdfPush, dims) == 16 &&
              offsetof(SdfPush, work) == 32 && offsetof(SdfPush, params) == 48);

namespace {

using Clock = std::chrono::steady_clock;

// Split-vote nodes that get the generalized winding number; further ones keep the majority vote.
constexpr uint32_t kFallbackCapacity = 1u << 16;
constexpr uint32_t kPlaneRun = 8; // nodes per thread along v in sdf_propagate_plane.comp (kRun)
constexpr uint32_t kJumpRun = 8;  // nodes per thread in sdf_jump.comp (kRun)
double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

ProgramDesc desc(const char* name, const uint32_t* spirv, size_t bytes,
                 std::vector<uint32_t> bindings, std::vector<uint32_t> specialization = {}) {
  ProgramDesc d;
  d.name = name;
  d.spirv = spirv;
  d.spirvBytes = bytes;
  d.bindings = std::move(bindings);
  d.pushConstantBytes = sizeof(SdfPush);
  d.specialization = std::move(specialization);
  return d;
}

// The offer limits of plane sweep `sweep` (numbered from 1 in the order +x, -x, +y, -y, +z, -z,
// repeating per round), packed for sdf_propagate_plane.comp: byte e = 3 * column + row of the
// result (x = bytes 0-3, y = 4-7, z = 8) is 1 + the last earlier sweep whose window also held
// the neighbour at that entry's offset, or 0 if none did.
glm::uvec3 planeOfferLimits(int sweep) {
  auto axisOf = [](int s) { return ((s - 1) % 6) / 2; };
  auto behind = [](int s) { return (s - 1) % 2 == 0 ? -1 : 1; }; // offset of the window plane
  const int axis = axisOf(sweep), uAxis = axis == 0 ? 1 : 0, vAxis = axis == 2 ? 1 : 2;
  uint32_t words[3] = {0, 0, 0};
  for (int column = 0; column < 3; ++column)
    for (int row = 0; row < 3; ++row) {
      glm::ivec3 offset(0);
      offset[axis] = behind(sweep);
      offset[uAxis] = column - 1;
      offset[vAxis] = row - 1;
      uint32_t limit = 0;
      for (int earlier = sweep - 1; earlier >= 1; --earlier)
        if (offset[axisOf(earlier)] == behind(earlier)) {
          limit = uint32_t(earlier + 1);
          break;
        }
      const int e = 3 * column + row;
      words[e / 4] |= limit << (8 * (e % 4));
    }
  return glm::uvec3(words[0], words[1], words[2]);
}

void checkInputs(const TriangleMesh& mesh, const GridSpec& grid) {
  if (mesh.triangleCount() == 0)
    throw InputError("mesh: no triangles");
  if (mesh.triangleCount() > kSdfMaxTriangles)
    throw InputError("mesh: " + std::to_string(mesh.triangleCount()) + " triangles, over the " +
                     std::to_string(kSdfMaxTriangles) + " the GPU distance field numbers");
  for (size_t i = 0; i < mesh.indices.size(); ++i)
    if (mesh.indices[i] >= mesh.positions.size())
      throw InputError("mesh: triangle " + std::to_string(i / 3) + " index " +
                       std::to_string(mesh.indices[i]) + " is past the vertex count " +
                       std::to_string(mesh.positions.size()));
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    glm::vec3 p = mesh.positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InputError("mesh: vertex " + std::to_string(i) + " is not finite");
  }
  if (grid.dims.x < 1 || grid.dims.y < 1 || grid.dims.z < 1 || !(grid.voxel > 0.0f) ||
      !std::isfinite(grid.voxel))
    throw InputError("grid: dims " + std::to_string(grid.dims.x) + "x" +
                     std::to_string(grid.dims.y) + "x" + std::to_string(grid.dims.z) + ", voxel " +
                     std::to_string(grid.voxel) + " is empty or invalid");
  if (grid.dims.x > 65535 || grid.dims.y > 65535 || grid.dims.z > 65535)
    throw InputError("grid: a side over 65535 samples");
}

// Work items of one kind, bucketed by the slab they write.
using SlabItems = std::vector<std::vector<glm::uvec4>>;

uint32_t pack16(int lo, int hi) {
  return uint32_t(lo) | (uint32_t(hi) << 16);
}

// Band items (triangle, i0 | j0 << 16, k0 | k1 << 16, i1 | j1 << 16): bricks near the triangle,
// bucketed by the slab they write: slabs of `layers` z-layers (slabAxis 2) or x-planes (0).
void bandItems(const std::vector<glm::vec3>& tri, const GridSpec& grid, float band, int layers,
               int slabAxis, SlabItems& out) {
  const glm::ivec3 dims = grid.dims;
  const float voxel = grid.voxel;
  const int brick = int(kSdfBrick);
  for (uint32_t t = 0; t * 3 < tri.size(); ++t) {
    glm::vec3 a = tri[3 * t], b = tri[3 * t + 1], c = tri[3 * t + 2];
    // Clamped to just outside the grid before converting, so far-away meshes stay in range.
    glm::vec3 lo = glm::clamp((glm::min(a, glm::min(b, c)) - band - grid.origin) / voxel,
                              glm::vec3(-1.0f), glm::vec3(dims));
    glm::vec3 hi = glm::clamp((glm::max(a, glm::max(b, c)) + band - grid.origin) / voxel,
                              glm::vec3(-1.0f), glm::vec3(dims));
    glm::ivec3 n0 = glm::max(glm::ivec3(glm::ceil(lo)), glm::ivec3(0));
    glm::ivec3 n1 = glm::min(glm::ivec3(glm::floor(hi)), dims - 1);
    if (glm::any(glm::greaterThan(n0, n1)))
      continue;
    // The end of the brick from c0 along `axis`: bricks never cross a slab boundary.
    auto brickEnd = [&](int axis, int c0, int last) {
      int c1 = std::min(c0 + brick, last + 1);
      return axis == slabAxis ? std::min(c1, (c0 / layers + 1) * layers) : c1;
    };
    for (int k0 = n0.z, k1; k0 <= n1.z; k0 = k1) {
      k1 = brickEnd(2, k0, n1.z);
      for (int j0 = n0.y; j0 <= n1.y; j0 += brick)
        for (int i0 = n0.x, i1; i0 <= n1.x; i0 = i1) {
          i1 = brickEnd(0, i0, n1.x);
          int j1 = std::min(j0 + brick, n1.y + 1);
          glm::vec3 first(i0, j0, k0), last(i1 - 1, j1 - 1, k1 - 1);
          glm::vec3 centre = grid.origin + voxel * 0.5f * (first + last);
          float reach = band + 0.5f * voxel * glm::length(last - first);
          if (shared::pointTriangleDistanceSquared(centre, a, b, c) <= reach * reach)
            out[size_t((slabAxis == 0 ? i0 : k0) / layers)].push_back(
                glm::uvec4(t, pack16(i0, j0), pack16(k0, k1), pack16(i1, j1)));
        }
    }
  }
}

// Crossing items (triangle, axis, u0 | v0 << 16, u1 | v1 << 16): tiles of the lines along `axis`
// whose shifted position falls in the triangle's projected bounds (one line of margin for
// rounding; the shader's exact test decides), bucketed by the slab of the nodes they write.
void crossingItems(const std::vector<glm::vec3>& tri, const GridSpec& grid, int layers,
                   SlabItems& out) {
  const glm::ivec3 dims = grid.dims;
  const float voxel = grid.voxel;
  const int tile = int(kSdfTile);
  const float shift[2] = {kSdfRayShiftU, kSdfRayShiftV};
  for (uint32_t t = 0; t * 3 < tri.size(); ++t) {
    glm::vec3 a = tri[3 * t], b = tri[3 * t + 1], c = tri[3 * t + 2];
    glm::vec3 lo = (glm::min(a, glm::min(b, c)) - grid.origin) / voxel;
    glm::vec3 hi = (glm::max(a, glm::max(b, c)) - grid.origin) / voxel;
    for (int axis = 0; axis < 3; ++axis) {
      int au = axis == 0 ? 1 : 0, av = axis == 2 ? 1 : 2;
      int range[2][2];
      bool empty = false;
      for (int w = 0; w < 2; ++w) {
        int ax = w == 0 ? au : av;
        float l = std::max(lo[ax] - shift[w], -1.0f),
              h = std::min(hi[ax] - shift[w], float(dims[ax]));
        range[w][0] = std::max(int(std::ceil(l)) - 1, 0);
        range[w][1] = std::min(int(std::floor(h)) + 1, dims[ax] - 1);
        empty = empty || range[w][0] > range[w][1];
      }
      // Nodes the crossings land on along the axis: first node past the crossing, clamped to 0.
      float rl = std::max(lo[axis], -2.0f), rh = std::min(hi[axis], float(dims[axis]) + 2.0f);
      int first = int(std::floor(rl)) + 1 - 1, last = int(std::floor(rh)) + 1 + 1;
      if (empty || first > dims[axis] - 1)
        continue;
      first = std::clamp(first, 0, dims[axis] - 1);
      last = std::clamp(last, 0, dims[axis] - 1);
      auto emit = [&](int slab, int v0, int v1) {
        for (int vs = v0; vs <= v1; vs += tile)
          for (int us = range[0][0]; us <= range[0][1]; us += tile)
            out[size_t(slab)].push_back(glm::uvec4(
                t, uint32_t(axis), pack16(us, vs),
                pack16(std::min(us + tile, range[0][1] + 1), std::min(vs + tile, v1 + 1))));
      };
      if (axis == 2) {
        for (int slab = first / layers; slab <= last / layers; ++slab)
          emit(slab, range[1][0], range[1][1]);
      } else { // v is k: split the tiles at slab boundaries
        for (int k0 = range[1][0]; k0 <= range[1][1];) {
          int slab = k0 / layers;
          int k1 = std::min(range[1][1], (slab + 1) * layers - 1);
          emit(slab, k0, k1);
          k0 = k1 + 1;
        }
      }
    }
  }
}

// Vertex stars for sdf_walk.comp: corners welded by exact position (glTF bodies split vertices
// at seams), then (welded vertex of each corner, CSR offsets per vertex, star triangle ids).
std::vector<uint32_t> vertexStars(const std::vector<glm::vec3>& tri, uint32_t& offsetsBase,
                                  uint32_t& starBase) {
  const uint32_t corners = uint32_t(tri.size());
  std::vector<uint32_t> order(corners);
  for (uint32_t i = 0; i < corners; ++i)
    order[i] = i;
  auto less = [&](uint32_t a, uint32_t b) {
    const glm::vec3 &p = tri[a], &q = tri[b];
    return p.x != q.x ? p.x < q.x : (p.y != q.y ? p.y < q.y : p.z < q.z);
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<uint32_t> out(size_t(corners) * 2 + corners + 1);
  uint32_t vertices = 0;
  for (uint32_t i = 0; i < corners; ++i) {
    if (i > 0 && less(order[i - 1], order[i]))
      ++vertices;
    out[order[i]] = vertices;
  }
  vertices += corners > 0;
  offsetsBase = corners;
  starBase = corners + vertices + 1;
  out.resize(size_t(starBase) + corners);
  uint32_t* offsets = out.data() + offsetsBase;
  std::fill(offsets, offsets + vertices + 1, 0u);
  for (uint32_t c = 0; c < corners; ++c)
    ++offsets[out[c] + 1];
  for (uint32_t v = 0; v < vertices; ++v)
    offsets[v + 1] += offsets[v];
  std::vector<uint32_t> fill(offsets, offsets + vertices);
  for (uint32_t c = 0; c < corners; ++c)
    out[starBase + fill[out[c]]++] = c / 3;
  return out;
}

// A field of 8-byte nodes cut into slabs of slabNodes[s] nodes (sdf_shared.h): one storage texel
// buffer whose slabs are ranges slabStride nodes apart (`whole`: the plane sweeps read it as
// texels), or one buffer per slab. Sizes padded to 16 bytes for the clear shader's vector stores.
std::vector<Buffer> createStateSlabs(Context& ctx, const std::vector<uint64_t>& slabNodes,
                                     uint64_t slabStride, bool whole, const std::string& name) {
  std::vector<Buffer> buffers;
  if (whole)
    buffers.push_back(ctx.createTexelBuffer(slabStride * slabNodes.size() * 8,
                                            MemoryKind::DeviceLocal, name, VK_FORMAT_R32G32_UINT));
  else
    for (size_t s = 0; s < slabNodes.size(); ++s)
      buffers.push_back(ctx.createBuffer((slabNodes[s] * 8 + 15) / 16 * 16, MemoryKind::DeviceLocal,
                                         name + " slab " + std::to_string(s)));
  return buffers;
}

// kSdfMaxSlabs views of createStateSlabs' slabs for a binding array; entries past the last slab
// repeat slab 0 (every descriptor must be valid), never accessed.
std::vector<BufferView> stateSlabViews(const std::vector<Buffer>& buffers,
                                       const std::vector<uint64_t>& slabNodes, uint64_t slabStride,
                                       bool whole) {
  std::vector<BufferView> views;
  for (uint32_t s = 0; s < kSdfMaxSlabs; ++s) {
    const size_t slab = s < slabNodes.size() ? s : 0;
    if (whole)
      views.emplace_back(buffers[0], slab * slabStride * 8, (slabNodes[slab] * 8 + 15) / 16 * 16);
    else
      views.emplace_back(buffers[slab]);
  }
  return views;
}

// Threads for `count` items: a 2D fold, as one axis is limited to 65535 workgroups.
glm::uvec3 itemThreads(size_t count) {
  const size_t row = size_t(4096) * 64;
  size_t x = std::min(count, row);
  return glm::uvec3(uint32_t(x), x ? uint32_t((count + x - 1) / x) : 0u, 1u);
}

} // namespace

SdfGpuSolver::SdfGpuSolver(Context& ctx) : ctx_(ctx) {
  const uint32_t slabs = kSdfMaxSlabs;
  clear_ = Program(ctx, desc("sdf_clear", kSdfClearSpv, sizeof(kSdfClearSpv), {slabs, slabs}));
  for (uint32_t xMajor = 0; xMajor < 2; ++xMajor)
    band_[xMajor] = Program(ctx, desc(xMajor ? "sdf_band x-major" : "sdf_band", kSdfBandSpv,
                                      sizeof(kSdfBandSpv), {1, 1, slabs}, {xMajor}));
  crossings_ = Program(
      ctx, desc("sdf_crossings", kSdfCrossingsSpv, sizeof(kSdfCrossingsSpv), {1, 1, slabs}));
  for (uint32_t axis = 0; axis < 3; ++axis)
    propagate_[axis] = Program(
        ctx, desc("sdf_propagate", kSdfPropagateSpv, sizeof(kSdfPropagateSpv), {1, slabs}, {axis}));
  for (uint32_t axis = 0; axis < 3; ++axis)
    for (uint32_t whole = 0; whole < 2; ++whole)
      (whole ? propagatePlaneWhole_ : propagatePlane_)[axis] =
          Program(ctx, desc("sdf_propagate_plane", kSdfPropagatePlaneSpv,
                            sizeof(kSdfPropagatePlaneSpv), {1, slabs, 1}, {axis, whole, 0}));
  for (uint32_t whole = 0; whole < 2; ++whole)
    propagatePlaneXMajor_[whole] =
        Program(ctx, desc("sdf_propagate_plane x-major", kSdfPropagatePlaneSpv,
                          sizeof(kSdfPropagatePlaneSpv), {1, slabs, 1}, {0, whole, 1}));
  for (uint32_t toX = 0; toX < 2; ++toX)
    for (uint32_t whole = 0; whole < 2; ++whole)
      transpose_[toX][whole] = Program(
          ctx, desc(toX ? "sdf_transpose to x-major" : "sdf_transpose back", kSdfTransposeSpv,
                    sizeof(kSdfTransposeSpv), {slabs, slabs, 1}, {toX, whole}));
  for (uint32_t axis = 0; axis < 2; ++axis)
    winding_[axis] =
        Program(ctx, desc("sdf_winding", kSdfWindingSpv, sizeof(kSdfWindingSpv), {slabs}, {axis}));
  finalize_ = Program(
      ctx, desc("sdf_finalize", kSdfFinalizeSpv, sizeof(kSdfFinalizeSpv), {1, slabs, slabs}));
  fallback_ =
      Program(ctx, desc("sdf_fallback", kSdfFallbackSpv, sizeof(kSdfFallbackSpv), {1, 1, 1}));
  upsample_ =
      Program(ctx, desc("sdf_upsample", kSdfUpsampleSpv, sizeof(kSdfUpsampleSpv), {1, slabs}));
  jump_ = Program(ctx, desc("sdf_jump", kSdfJumpSpv, sizeof(kSdfJumpSpv), {1, slabs, slabs, 1}));
  walk_ = Program(ctx, desc("sdf_walk", kSdfWalkSpv, sizeof(kSdfWalkSpv), {1, 1, slabs}));
}

ScalarField SdfGpuSolver::compute(const TriangleMesh& mesh, const GridSpec& grid,
                                  const SdfGpuOptions& options, SdfGpuTimings* timings) {
  Clock::time_point wallStart = Clock::now();
  checkInputs(mesh, grid);
  const DeviceInfo& device = ctx_.device();
  if (!device.int64Atomics || !device.dynamicBufferIndex)
    throw VulkanError(device.name +
                      ": the GPU distance field needs shaderInt64, shaderBufferInt64Atomics and "
                      "shaderStorageBufferArrayDynamicIndexing");

  // Slab plan: whole z-layers of 8-byte state per binding.
  const glm::ivec3 dims = grid.dims;
  const uint64_t layerNodes = uint64_t(dims.x) * uint64_t(dims.y);
  uint64_t limit = device.maxStorageBufferRange;
  if (options.maxBindingBytes)
    limit = std::min(limit, options.maxBindingBytes);
  if (device.maxAllocationSize)
    limit = std::min(limit, device.maxAllocationSize);
  // 16 bytes kept for the padding of each slab (see the clear shader).
  uint64_t layers = std::min<uint64_t>((limit - 16) / (layerNodes * 8), uint64_t(dims.z));
  auto gridName = [&] {
    return std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z);
  };
  if (layers == 0)
    throw VulkanError("grid " + gridName() + ": one z-layer needs " +
                      std::to_string(layerNodes * 8) + " bytes, over the binding limit " +
                      std::to_string(limit));
  const uint32_t slabs = uint32_t((uint64_t(dims.z) + layers - 1) / layers);
  if (slabs > kSdfMaxSlabs)
    throw VulkanError("grid " + gridName() + ": needs " + std::to_string(slabs) + " slabs of " +
                      std::to_string(layers) + " layers (binding limit " + std::to_string(limit) +
                      " bytes), over the " + std::to_string(kSdfMaxSlabs) + " this stage binds");

  // The x-major copy's plan (see its buffers below). When nothing runs before the first x sweep
  // (no line rounds), the clear and the band write the copy directly, the z-slab state needs no
  // clear (the copy back writes every node of it), and the first copy to x-major is saved.
  const uint64_t planeNodesX = uint64_t(dims.y) * uint64_t(dims.z);
  const uint64_t planesX = std::min<uint64_t>((limit - 16) / (planeNodesX * 8), uint64_t(dims.x));
  const uint32_t slabsX = planesX ? uint32_t((uint64_t(dims.x) + planesX - 1) / planesX) : 0;
  const bool xMajor =
      options.xMajorSweeps && !options.jumpFlood && std::clamp(options.coarseLevels, 0, 8) == 0 &&
      std::clamp(options.planeRounds, 0, 42) > 0 && planesX > 0 && slabsX <= kSdfMaxSlabs;
  const bool bandXMajor = xMajor && options.lineRounds <= 0;

  // Triangles and work items.
  Clock::time_point prepareStart = Clock::now();
  std::vector<glm::vec3> tri(mesh.indices.size());
  for (size_t i = 0; i < mesh.indices.size(); ++i)
    tri[i] = mesh.positions[mesh.indices[i]];
  std::vector<glm::vec4> triData(tri.size()), sphereData(tri.size() / 3);
  for (size_t i = 0; i < tri.size(); ++i)
    triData[i] = glm::vec4(tri[i], 0.0f);
  // Bounding spheres (centroid, radius grown for rounding) for the jump flooding's culling.
  for (size_t t = 0; t < sphereData.size(); ++t) {
    glm::vec3 centre = (tri[3 * t] + tri[3 * t + 1] + tri[3 * t + 2]) / 3.0f;
    float radius = std::max({glm::length(tri[3 * t] - centre), glm::length(tri[3 * t + 1] - centre),
                             glm::length(tri[3 * t + 2] - centre)});
    sphereData[t] = glm::vec4(centre, radius * (1.0f + 1e-5f));
  }
  std::vector<PreparedTriangle> preparedData(sphereData.size());
  for (size_t t = 0; t < preparedData.size(); ++t)
    preparedData[t] = prepareTriangle(tri[3 * t], tri[3 * t + 1], tri[3 * t + 2]);
  SlabItems band(bandXMajor ? slabsX : slabs), crossings(slabs);
  bandItems(tri, grid, options.bandVoxels * grid.voxel, int(bandXMajor ? planesX : layers),
            bandXMajor ? 0 : 2, band);
  crossingItems(tri, grid, int(layers), crossings);
  bool seeded = std::any_of(band.begin(), band.end(), [](const auto& v) { return !v.empty(); });
  if (!seeded) { // the mesh lies outside the grid: seed propagation from one node
    glm::ivec3 node = glm::clamp(glm::ivec3(glm::round((tri[0] - grid.origin) / grid.voxel)),
                                 glm::ivec3(0), dims - 1);
    band[size_t(bandXMajor ? node.x / int(planesX) : node.z / int(layers))].push_back(glm::uvec4(
        0, pack16(node.x, node.y), pack16(node.z, node.z + 1), pack16(node.x + 1, node.y + 1)));
  }
  auto flatten = [](const SlabItems& items, std::vector<glm::uvec4>& flat,
                    std::vector<size_t>& begin) {
    for (const auto& v : items) {
      begin.push_back(flat.size());
      flat.insert(flat.end(), v.begin(), v.end());
    }
    begin.push_back(flat.size());
    if (flat.empty())
      flat.push_back(glm::uvec4(0)); // buffers cannot be empty; no dispatch reads it
  };
  uint32_t starOffsets = 0, starTriangles = 0;
  std::vector<uint32_t> stars;
  if (options.walkSteps > 0)
    stars = vertexStars(tri, starOffsets, starTriangles);
  else
    stars.push_back(0u);
  std::vector<glm::uvec4> bandFlat, crossFlat;
  std::vector<size_t> bandBegin, crossBegin;
  flatten(band, bandFlat, bandBegin);
  flatten(crossings, crossFlat, crossBegin);
  double prepareMs = msSince(prepareStart);

  Clock::time_point uploadStart = Clock::now();
  Buffer triangles = ctx_.createBuffer(triData.size() * sizeof(glm::vec4), MemoryKind::DeviceLocal,
                                       "sdf triangles");
  Buffer bandBuffer = ctx_.createBuffer(bandFlat.size() * sizeof(glm::uvec4),
                                        MemoryKind::DeviceLocal, "sdf band items");
  Buffer crossBuffer = ctx_.createBuffer(crossFlat.size() * sizeof(glm::uvec4),
                                         MemoryKind::DeviceLocal, "sdf crossing items");
  ctx_.upload(triangles, triData.data(), triangles.size());
  Buffer spheres = ctx_.createBuffer(sphereData.size() * sizeof(glm::vec4), MemoryKind::DeviceLocal,
                                     "sdf triangle spheres");
  ctx_.upload(spheres, sphereData.data(), spheres.size());
  Buffer prepared = ctx_.createTexelBuffer(preparedData.size() * sizeof(PreparedTriangle),
                                           MemoryKind::DeviceLocal, "sdf prepared triangles");
  ctx_.upload(prepared, preparedData.data(), prepared.size());
  ctx_.upload(bandBuffer, bandFlat.data(), bandBuffer.size());
  ctx_.upload(crossBuffer, crossFlat.data(), crossBuffer.size());
  Buffer starBuffer =
      ctx_.createBuffer(stars.size() * sizeof(uint32_t), MemoryKind::DeviceLocal, "sdf stars");
  ctx_.upload(starBuffer, stars.data(), starBuffer.size());
  double uploadMs = msSince(uploadStart);

  std::vector<uint64_t> slabNodes;
  for (uint32_t s = 0; s < slabs; ++s)
    slabNodes.push_back(std::min<uint64_t>(layers, uint64_t(dims.z) - s * layers) * layerNodes);
  // The field buffers are kept for the next call of the same slab layout: fresh memory costs a
  // page fault per 4 KiB on first touch (lavapipe: over a second at 512^3). Every call clears
  // them, so reuse is invisible in the result.
  // The plane sweeps read the state through one storage texel buffer over all slabs (lavapipe
  // cannot index an array of texel buffers): then the slabs are ranges of one buffer, slab s at
  // node s * slabStride, aligned for storage-buffer offsets. Grids past maxTexelBufferElements
  // nodes, or devices with a coarser offset alignment, keep one buffer per slab and the plane
  // sweeps read the storage buffers instead.
  assert(uint64_t(layers) * layerNodes < (uint64_t(1) << 32) - kSdfSlabAlignNodes);
  const uint64_t slabStride = sdfSlabStride(uint32_t(layers), uint32_t(layerNodes));
  const uint64_t alignment = ctx_.device().minStorageBufferOffsetAlignment;
  const bool wholeView = slabStride * slabs <= ctx_.device().maxTexelBufferElements &&
                         alignment > 0 && (kSdfSlabAlignNodes * 8) % alignment == 0;
  if (slabNodes != cachedSlabNodes_ || wholeView != cachedWholeView_) {
    state_.clear();
    stateNext_.clear();
    scratch_.clear();
    cachedSlabNodes_.clear();
    state_ = createStateSlabs(ctx_, slabNodes, slabStride, wholeView, "sdf state");
    for (uint32_t s = 0; s < slabs; ++s) // padded to 16 bytes for the clear shader
      scratch_.push_back(ctx_.createBuffer((slabNodes[s] * 4 + 15) / 16 * 16,
                                           MemoryKind::DeviceLocal,
                                           "sdf scratch slab " + std::to_string(s)));
    cachedSlabNodes_ = slabNodes;
    cachedWholeView_ = wholeView;
  }
  if (!stateImageDummy_)
    stateImageDummy_ = ctx_.createTexelBuffer(16, MemoryKind::DeviceLocal, "sdf state (unused)",
                                              VK_FORMAT_R32G32_UINT);
  if (options.jumpFlood && stateNext_.empty())
    for (uint32_t s = 0; s < slabs; ++s)
      stateNext_.push_back(ctx_.createBuffer((slabNodes[s] * 8 + 15) / 16 * 16,
                                             MemoryKind::DeviceLocal,
                                             "sdf state ping-pong slab " + std::to_string(s)));
  const std::vector<Buffer>& scratch = scratch_;
  // Unused array entries repeat slab 0 (every descriptor must be valid); never accessed.
  const std::vector<BufferView> stateViews =
      stateSlabViews(state_, slabNodes, slabStride, wholeView);
  std::vector<BufferView> nextViews, scratchViews;
  for (uint32_t s = 0; s < kSdfMaxSlabs; ++s) {
    const uint32_t slab = s < slabs ? s : 0;
    if (options.jumpFlood)
      nextViews.emplace_back(stateNext_[slab]);
    scratchViews.emplace_back(scratch[slab]);
  }
  const Buffer& stateImage = wholeView ? state_[0] : stateImageDummy_;

  // The x plane sweeps run on an x-major copy of the state (sdf_transpose.comp): x-slabs of
  // planesX whole x-planes, each slab one binding, as one texel buffer of aligned ranges when it
  // fits (as above). In the z-slab layout the lanes of an x-plane sit a whole x-row apart, so
  // every 8-lane access touches 8 cache lines (and pages) and a plane's pass strides over the
  // whole grid; the copy costs one strided access per node each way instead of about four per
  // node per sweep. Only for plane sweeps on the full grid (on a coarse sub-grid the copy of
  // every node would cost more than the sweeps), and only when the x-slabs fit the bindings.
  // The copy holds 8 more bytes per node, kept for the next call like the other buffers.
  std::vector<uint64_t> slabNodesX;
  if (xMajor)
    for (uint32_t s = 0; s < slabsX; ++s)
      slabNodesX.push_back(std::min<uint64_t>(planesX, uint64_t(dims.x) - s * planesX) *
                           planeNodesX);
  const uint64_t slabStrideX = xMajor ? sdfSlabStride(uint32_t(planesX), uint32_t(planeNodesX)) : 0;
  const bool wholeViewX = xMajor && slabStrideX * slabsX <= ctx_.device().maxTexelBufferElements &&
                          alignment > 0 && (kSdfSlabAlignNodes * 8) % alignment == 0;
  if (xMajor && (slabNodesX != cachedSlabNodesX_ || wholeViewX != cachedWholeViewX_)) {
    stateX_.clear();
    cachedSlabNodesX_.clear();
    stateX_ = createStateSlabs(ctx_, slabNodesX, slabStrideX, wholeViewX, "sdf state x-major");
    cachedSlabNodesX_ = slabNodesX;
    cachedWholeViewX_ = wholeViewX;
  }
  const std::vector<BufferView> stateXViews =
      xMajor ? stateSlabViews(stateX_, slabNodesX, slabStrideX, wholeViewX)
             : std::vector<BufferView>{};
  const Buffer& stateXImage = wholeViewX ? stateX_[0] : stateImageDummy_;

  SdfPush push{};
  push.originVoxel = glm::vec4(grid.origin, grid.voxel);
  push.dims = glm::uvec4(glm::uvec3(dims), uint32_t(layers));
  const float bandRadius = options.bandVoxels * grid.voxel;
  // The band keeps only writes within its radius, so that the result does not depend on how
  // nodes were grouped into bricks; a lone seed (mesh outside the grid) is kept at any distance.
  push.params = glm::vec4(seeded ? bandRadius * bandRadius : 3.0e38f, 0.0f, 0.0f, 0.0f);
  const glm::uvec3 lineThreads[3] = {glm::uvec3(dims.y, dims.z, 1), glm::uvec3(dims.x, dims.z, 1),
                                     glm::uvec3(dims.x, dims.y, 1)};

  CommandBatch batch(ctx_, 24);
  // With bandXMajor the clear and the band work on the x-major copy (its planes in dims.w).
  const uint32_t stateSlabs = bandXMajor ? slabsX : slabs;
  const std::vector<BufferView>& bandViews = bandXMajor ? stateXViews : stateViews;
  batch.beginStage("clear");
  for (uint32_t s = 0; s < std::max(slabs, stateSlabs); ++s) {
    const uint64_t stateNodes = s < stateSlabs ? (bandXMajor ? slabNodesX : slabNodes)[s] : 0;
    const uint64_t scratchNodes = s < slabs ? slabNodes[s] : 0;
    push.work = glm::uvec4(0, uint32_t(stateNodes), s, uint32_t(scratchNodes));
    batch.dispatch(clear_, {bandViews, scratchViews}, push,
                   itemThreads((std::max(stateNodes, scratchNodes) + 7) / 8));
  }
  batch.endStage();
  batch.barrier();

  batch.beginStage("band");
  if (bandXMajor)
    push.dims.w = uint32_t(planesX);
  for (uint32_t s = 0; s < stateSlabs; ++s) {
    push.work = glm::uvec4(uint32_t(bandBegin[s]), uint32_t(bandBegin[s + 1] - bandBegin[s]), s, 0);
    batch.dispatch(band_[bandXMajor ? 1 : 0], {{triangles}, {bandBuffer}, bandViews}, push,
                   itemThreads(push.work.y));
  }
  push.dims.w = uint32_t(layers);
  batch.endStage();
  batch.beginStage("crossings"); // independent of the band: no barrier between them
  for (uint32_t s = 0; s < slabs; ++s) {
    push.work =
        glm::uvec4(uint32_t(crossBegin[s]), uint32_t(crossBegin[s + 1] - crossBegin[s]), s, 0);
    batch.dispatch(crossings_, {{triangles}, {crossBuffer}, scratchViews}, push,
                   itemThreads(push.work.y));
  }
  batch.endStage();
  batch.barrier();

  batch.beginStage("propagate");
  push.params.x = bandRadius * bandRadius; // the propagation skips nodes inside the band
  // Coarse to fine: the full schedule (lineRounds, then planeRounds) on the sub-grid of every
  // 2^coarseLevels-th node, then refineRounds of line sweeps on each finer sub-grid. A coarse
  // level moves candidates 2^L voxels per step for 1/8^L of the work; the finer rounds refine.
  const std::vector<BufferView>* finalViews = &stateViews;
  if (options.jumpFlood) {
    // Jump flooding: each pass reads one buffer of the pair and writes every node of the other,
    // so the result does not depend on thread order (or on the slab split).
    const std::vector<BufferView>* views[2] = {&stateViews, &nextViews};
    int current = 0;
    auto pass = [&](uint32_t step) {
      push.work = glm::uvec4(1, step, 0, 0);
      batch.dispatch(
          jump_, {{triangles}, *views[current], *views[1 - current], {spheres}}, push,
          glm::uvec3(step * ((uint32_t(dims.x) + kJumpRun * step - 1) / (kJumpRun * step)),
                     uint32_t(dims.y), uint32_t(dims.z)));
      batch.barrier();
      current = 1 - current;
    };
    const uint32_t longest = uint32_t(std::max({dims.x, dims.y, dims.z}));
    for (uint32_t step = longest > 1 ? std::bit_floor(longest - 1) : 0; step >= 1; step /= 2)
      pass(step);
    for (int e = 0; e < options.jumpExtraPasses; ++e)
      pass(1);
    finalViews = views[current];
  } else {
    const int coarseLevels = std::clamp(options.coarseLevels, 0, 8);
    for (int level = coarseLevels; level >= 0; --level) {
      if (level != coarseLevels) { // a stage per level, so the bench shows where the time goes
        batch.endStage();
        batch.beginStage(level == 0 ? "propagate fine"
                                    : "propagate level " + std::to_string(level));
      }
      const uint32_t stride = 1u << level;
      const bool coarsest = level == coarseLevels;
      if (!coarsest && options.upsample) {
        push.work = glm::uvec4(2 * stride, 0, 0, 0);
        batch.dispatch(upsample_, {{triangles}, stateViews}, push,
                       (glm::uvec3(dims) + glm::uvec3(stride - 1)) / stride);
        batch.barrier();
      }
      const int lineRounds = coarsest ? options.lineRounds : options.refineRounds;
      // Stamps number at most kSdfMaxSweeps sweeps (6 per round).
      const int planeRounds = coarsest ? std::clamp(options.planeRounds, 0, 42) : 0;
      for (int round = 0; round < lineRounds; ++round)
        for (int axis = 0; axis < 3; ++axis) {
          push.work = glm::uvec4(stride, 0, 0, 0);
          glm::uvec3 threads = (lineThreads[axis] + glm::uvec3(stride - 1)) / stride;
          threads.z = 1;
          batch.dispatch(propagate_[axis], {{prepared}, stateViews}, push, threads);
          batch.barrier();
        }
      // Plane rounds: planes along +-x, +-y, +-z, one dispatch and barrier per plane; sweeps
      // numbered from 1 for the stamps. The x sweeps of each round run on the x-major copy
      // when there is one: copied there before them and back after.
      // The first round's sweeps and copies are stages of their own on the full grid (the
      // bench shows each), later rounds share one.
      const bool sweepStages = level == 0 && coarseLevels == 0;
      const glm::uvec3 transposeThreads(uint32_t(dims.y), (uint32_t(dims.x) + 7) / 8,
                                        uint32_t(dims.z)); // sdf_transpose.comp's kRun = 8
      bool laterRounds = false;
      auto stage = [&](int round, const std::string& name) {
        if (!sweepStages || laterRounds)
          return;
        laterRounds = round > 0;
        batch.endStage();
        batch.beginStage(round == 0 ? "propagate " + name : std::string("propagate rounds 2+"));
      };
      for (int round = 0; round < planeRounds; ++round)
        for (int axis = 0; axis < 3; ++axis)
          for (int direction = 0; direction < 2; ++direction) {
            const int sweep = 1 + 6 * round + 2 * axis + direction;
            const bool onX = xMajor && axis == 0;
            if (onX && direction == 0 && !(bandXMajor && round == 0)) {
              stage(round, "copy to x-major");
              push.work = glm::uvec4(uint32_t(planesX), uint32_t(slabStride), 0, 0);
              batch.dispatch(transpose_[1][wholeView ? 1 : 0],
                             {stateViews, stateXViews, {stateImage}}, push, transposeThreads);
              batch.barrier();
            }
            if (onX && direction == 0)
              push.dims.w = uint32_t(planesX); // the x-major slabs' planes (see the shader)
            stage(round, std::string(direction ? "-" : "+") + char('x' + axis));
            const uint32_t planes = (uint32_t(dims[axis]) - 1) / stride + 1;
            glm::uvec3 runs = (lineThreads[axis] + glm::uvec3(stride - 1)) / stride;
            runs.y = (runs.y + kPlaneRun - 1) / kPlaneRun;
            runs.z = 1;
            const glm::uvec3 limits = planeOfferLimits(sweep);
            push.params.y = std::bit_cast<float>(limits.x);
            push.params.z = std::bit_cast<float>(limits.y);
            push.params.w = std::bit_cast<float>(limits.z);
            for (uint32_t s = 1; s < planes; ++s) {
              uint32_t t = (direction == 0 ? s : planes - 1 - s) * stride;
              push.work =
                  glm::uvec4(t, direction == 0 ? t - stride : t + stride, stride, uint32_t(sweep));
              if (onX)
                batch.dispatch(propagatePlaneXMajor_[wholeViewX ? 1 : 0],
                               {{prepared}, stateXViews, {stateXImage}}, push, runs);
              else
                batch.dispatch(wholeView ? propagatePlaneWhole_[axis] : propagatePlane_[axis],
                               {{prepared}, stateViews, {stateImage}}, push, runs);
              batch.barrier();
            }
            if (onX && direction == 1) {
              stage(round, "copy back");
              push.dims.w = uint32_t(layers);
              push.work = glm::uvec4(uint32_t(planesX), uint32_t(slabStrideX), 0, 0);
              batch.dispatch(transpose_[0][wholeViewX ? 1 : 0],
                             {stateViews, stateXViews, {stateXImage}}, push, transposeThreads);
              batch.barrier();
            }
          }
      push.params = glm::vec4(push.params.x, 0.0f, 0.0f, 0.0f);
    }
  }
  batch.endStage();

  if (options.walkSteps > 0) {
    batch.beginStage("walk");
    const float walkRadius = options.walkVoxels * grid.voxel;
    push.params.y = options.walkVoxels > 0.0f ? walkRadius * walkRadius : 3.0e38f;
    for (uint32_t s = 0; s < slabs; ++s) {
      push.work = glm::uvec4(starOffsets, starTriangles, s, uint32_t(options.walkSteps));
      batch.dispatch(walk_, {{triangles}, {starBuffer}, *finalViews}, push,
                     itemThreads((slabNodes[s] + kSdfWalkRun - 1) / kSdfWalkRun));
    }
    batch.barrier();
    batch.endStage();
  }

  batch.beginStage("winding");
  for (int axis = 0; axis < 2; ++axis) {
    batch.dispatch(winding_[axis], {scratchViews}, push, lineThreads[axis]);
    batch.barrier();
  }
  batch.endStage();

  // Split-vote nodes: at most kFallbackCapacity of them get the winding number (the rest keep
  // the majority vote, counted in timings); chunks of triangles keep each thread's loop short.
  const uint32_t triangleCount = uint32_t(mesh.triangleCount());
  const uint32_t chunkSize = std::max<uint32_t>(4096u, (triangleCount + 63u) / 64u);
  const uint32_t chunks = (triangleCount + chunkSize - 1u) / chunkSize;
  if (chunkSize > 60000u)
    throw InputError("mesh: " + std::to_string(triangleCount) +
                     " triangles, over the 3840000 the GPU sign fallback handles");
  Buffer fallbackList =
      ctx_.createBuffer(4 * (1 + kFallbackCapacity), MemoryKind::DeviceLocal, "sdf fallback nodes");
  Buffer partials = ctx_.createBuffer(uint64_t(4) * kFallbackCapacity * chunks,
                                      MemoryKind::DeviceLocal, "sdf fallback partial sums");
  batch.beginStage("finalize");
  batch.fill(fallbackList, 0u, 0, 4);
  batch.barrier();
  push.work = glm::uvec4(triangleCount, kFallbackCapacity, 0, 0);
  batch.dispatch(finalize_, {{fallbackList}, *finalViews, scratchViews}, push, lineThreads[2]);
  batch.barrier();
  push.work = glm::uvec4(triangleCount, chunkSize, chunks, kFallbackCapacity);
  batch.dispatch(fallback_, {{triangles}, {fallbackList}, {partials}}, push,
                 glm::uvec3(kFallbackCapacity, chunks, 1));
  batch.endStage();
  batch.submit();

  Clock::time_point readbackStart = Clock::now();
  ScalarField field;
  field.grid = grid;
  field.values.resize(grid.sampleCount());
  for (uint32_t s = 0; s < slabs; ++s)
    ctx_.readback(scratch[s], field.values.data() + size_t(s) * layers * layerNodes,
                  slabNodes[s] * 4);
  uint32_t fallbackCount = 0;
  ctx_.readback(fallbackList, &fallbackCount, 4);
  const uint32_t listed = std::min(fallbackCount, kFallbackCapacity);
  if (listed > 0) {
    std::vector<uint32_t> nodes(listed);
    std::vector<float> sums(size_t(listed) * chunks);
    ctx_.readback(fallbackList, nodes.data(), 4 * uint64_t(listed), 4);
    ctx_.readback(partials, sums.data(), 4 * sums.size());
    for (uint32_t e = 0; e < listed; ++e) {
      double total = 0.0;
      for (uint32_t c = 0; c < chunks; ++c)
        total += sums[size_t(e) * chunks + c];
      float& value = field.values[nodes[e]];
      value = total / (4.0 * M_PI) > 0.5 ? -std::abs(value) : std::abs(value);
    }
  }
  double readbackMs = msSince(readbackStart);

  if (timings) {
    timings->stages = batch.stageTimes();
    timings->gpuTotalMs = 0.0;
    for (const StageTime& st : timings->stages)
      timings->gpuTotalMs += st.ms;
    timings->prepareMs = prepareMs;
    timings->uploadMs = uploadMs;
    timings->readbackMs = readbackMs;
    timings->bandItems = bandBegin.back();
    timings->crossingItems = crossBegin.back();
    timings->slabs = slabs;
    timings->fallbackNodes = fallbackCount;
    timings->layersPerSlab = uint32_t(layers);
    timings->xMajorSlabs = xMajor ? slabsX : 0;
    timings->wallMs = msSince(wallStart);
  }
  return field;
}

ScalarField computeSdfGpu(Context& ctx, const TriangleMesh& mesh, const GridSpec& grid,
                          SdfGpuTimings* timings) {
  return computeSdfGpu(ctx, mesh, grid, SdfGpuOptions{}, timings);
}

ScalarField computeSdfGpu(Context& ctx, const TriangleMesh& mesh, const GridSpec& grid,
                          const SdfGpuOptions& options, SdfGpuTimings* timings) {
  Clock::time_point start = Clock::now();
  SdfGpuSolver solver(ctx);
  ScalarField field = solver.compute(mesh, grid, options, timings);
  if (timings)
    timings->wallMs = msSince(start); // pipelines included
  return field;
}

} // namespace gs::gpu
