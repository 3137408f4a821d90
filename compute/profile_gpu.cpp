// Profile garments on the GPU (compute/profile_gpu.h): per garment, one dispatch evaluates the
// threshold field into device slabs and folds it into the layers' envelope (min_j (F_j - gap)
// over the garments so far, what each later layer is measured against, starting from the ground
// of the garments beneath the design when it has one), then GPU marching cubes reads that field
// in place and only its mesh comes back.
//
// Work bound (engine/profile.h; ProfileOptions::bound, the default): one box and one brick list
// for all garments of the design. The box's layers of the garment field are cleared to NaN, the
// active bricks get the full evaluation and their neighbours the cheap values (far, deep or NaN,
// as the full evaluation gives where no stroke reaches), and marching cubes runs over the box:
// every crossing edge and gradient stencil lies within two nodes of an active brick, so the
// NaN elsewhere changes nothing, and the mesh is the unbounded path's (tests/test_profile_gpu).
// Unbounded, one dispatch evaluates every node of the grid.
#include "profile_gpu.h"

#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>

#include <glm/geometric.hpp>

#include "error.h"
#include "shaders/profile_shared.h"

#include "profile_threshold.spv.h"

namespace gs::gpu {

static_assert(sizeof(ProfilePush) == 128);
static_assert(offsetof(ProfilePush, dims) == 16 && offsetof(ProfilePush, band) == 32 &&
              offsetof(ProfilePush, blend) == 48 && offsetof(ProfilePush, flags) == 64 &&
              offsetof(ProfilePush, strokes) == 80 && offsetof(ProfilePush, strokesRight) == 96 &&
              offsetof(ProfilePush, box) == 112);

static_assert(kProfileBrickNodes == uint32_t(kProfileBrick));

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

Program makeThresholdProgram(Context& ctx, uint32_t mode, bool oneSlab, const char* name) {
  ProgramDesc d;
  d.name = name;
  d.spirv = kProfileThresholdSpv;
  d.spirvBytes = sizeof(kProfileThresholdSpv);
  d.bindings = {kProfileMaxSlabs, 1, 1, 1, 1, kProfileMaxSlabs, kProfileMaxSlabs, 1};
  d.pushConstantBytes = sizeof(ProfilePush);
  d.specialization = {mode, oneSlab ? 1u : 0u};
  return Program(ctx, d);
}

// Device slabs in the layout of `like`, uninitialised (the shader writes every node).
void makeSlabsLike(Context& ctx, const FieldSlabs& like, const std::string& name,
                   FieldSlabs& slabs) {
  bool reuse = slabs.buffers.size() == like.buffers.size() &&
               slabs.layersPerSlab == like.layersPerSlab && slabs.grid.dims == like.grid.dims;
  if (!reuse) {
    slabs.buffers.clear();
    for (size_t s = 0; s < like.buffers.size(); ++s)
      slabs.buffers.push_back(ctx.createBuffer(like.buffers[s].size(), MemoryKind::DeviceLocal,
                                               name + " slab " + std::to_string(s)));
  }
  slabs.grid = like.grid;
  slabs.layersPerSlab = like.layersPerSlab;
}

// Uploads `bytes` into `buffer`, growing it when too small (at least 16 bytes).
void uploadGrowing(Context& ctx, Buffer& buffer, const void* data, uint64_t bytes,
                   const std::string& name) {
  if (!buffer || buffer.size() < std::max<uint64_t>(bytes, 16))
    buffer = ctx.createBuffer(std::max<uint64_t>(bytes, 16), MemoryKind::DeviceLocal, name);
  if (bytes)
    ctx.upload(buffer, data, bytes);
}

} // namespace

ProfileGpuSolver::ProfileGpuSolver(Context& ctx, const ScalarField& bodyDistance,
                                   const ProfileOptions& options, uint64_t maxBindingBytes)
    : ctx_(ctx), field_(bodyDistance), options_(options), maxBindingBytes_(maxBindingBytes),
      mesher_(ctx) {
  const glm::ivec3 dims = bodyDistance.grid.dims;
  if (dims.x < 2 || dims.y < 2 || dims.z < 2 ||
      bodyDistance.values.size() != bodyDistance.grid.sampleCount())
    throw InputError("profile: the body's distance field does not match its grid");
  uploadFieldSlabs(ctx, bodyDistance, kProfileMaxSlabs, maxBindingBytes, "profile body", body_);
  // Every field has the body's slab layout, fixed from here on.
  const bool oneSlab = body_.buffers.size() == 1;
  threshold_ = makeThresholdProgram(ctx, kProfileModeEveryNode, oneSlab, "profile threshold");
  bricks_ = makeThresholdProgram(ctx, kProfileModeBricks, oneSlab, "profile threshold bricks");
  makeSlabsLike(ctx, body_, "profile garment field", garment_);
  makeSlabsLike(ctx, body_, "profile envelope", envelope_);
  if (options.bound)
    summary_ = summarizeProfileField(bodyDistance, options.threads);
}

void ProfileGpuSolver::build(const BodyAxes& axes, const Design& design, const std::string& source,
                             std::vector<ProfileGarment>& garments, ProfileGpuTimings* timings,
                             const ScalarField* over, uint64_t overVersion) {
  Clock::time_point buildStart = Clock::now();
  const GridSpec& grid = field_.grid;
  const ProfileOptions& options = options_;
  if (!(options.blendWidth > 0.0f) || !(options.skirtBlend > 0.0f))
    throw InputError(source + ": blend widths must be positive");
  validateAxes(axes, "");
  checkDesignAgainstAxes(design, axes, source);
  ProfileGpuTimings local;
  ProfileGpuTimings& time = timings ? *timings : local;
  time = {};
  const ProfileBand band =
      over ? profileBandOver(design, field_, *over, source) : profileBand(design, grid.voxel);

  Clock::time_point start = Clock::now();
  if (over && (overVersion == 0 || overVersion != groundVersion_ || ground_.empty())) {
    // The ground on the device (same grid and cap as the body field, so the same slab layout),
    // kept for the builds with its version; each build copies it into the envelope, which the
    // build overwrites.
    groundVersion_ = 0;
    uploadFieldSlabs(ctx_, *over, kProfileMaxSlabs, maxBindingBytes_, "profile ground", ground_);
    if (ground_.layersPerSlab != body_.layersPerSlab ||
        ground_.buffers.size() != body_.buffers.size())
      throw VulkanError("profile: the ground's slabs differ from the body field's");
    groundVersion_ = overVersion;
    time.groundSent = true;
  }
  if (band.anySkirt) {
    float hipY = axes.body.at(axes.hipT).y;
    if (!prismReady_ || prismHipY_ != hipY) {
      prismHost_ = profileHipPrism(field_, hipY, source, options.threads);
      uploadGrowing(ctx_, prism_, prismHost_.data(), 4 * prismHost_.size(), "profile prism");
      prismHipY_ = hipY;
      prismReady_ = true;
    }
  } else if (!prism_) {
    prism_ = ctx_.createBuffer(16, MemoryKind::DeviceLocal, "profile prism (unused)");
  }
  // The axes' frames exactly as the CPU's evaluator makes them.
  std::vector<glm::vec4> params(kProfileParamCount, glm::vec4(0.0f));
  params[kProfileParamBodyStart] = glm::vec4(axes.body.start, axes.body.length());
  params[kProfileParamBodyDir] = glm::vec4(glm::normalize(axes.body.end - axes.body.start), 0.0f);
  uint32_t armCount = 0;
  for (int a = 0; a < 2; ++a)
    if (axes.arms[a]) {
      const Axis& arm = *axes.arms[a];
      params[kProfileParamArms + 2 * armCount] = glm::vec4(arm.start, arm.length());
      params[kProfileParamArms + 2 * armCount + 1] =
          glm::vec4(glm::normalize(arm.end - arm.start), float(a));
      ++armCount;
    }
  uploadGrowing(ctx_, params_, params.data(), sizeof(glm::vec4) * params.size(), "profile params");
  // Every garment's strokes in one pair of buffers; per garment and axis, a range of strokes.
  std::vector<glm::uvec2> strokes;
  std::vector<glm::vec2> points;
  std::vector<std::array<glm::uvec2, 3>> ranges(design.garments.size());
  for (size_t gi = 0; gi < design.garments.size(); ++gi)
    for (int axis = 0; axis < 3; ++axis) {
      const std::vector<ProfileStroke>& list = design.garments[gi].strokes[axis];
      ranges[gi][axis] = glm::uvec2(uint32_t(strokes.size()), uint32_t(list.size()));
      for (const ProfileStroke& s : list) {
        strokes.emplace_back(uint32_t(points.size()), uint32_t(s.size()));
        for (const ProfilePoint& p : s)
          points.emplace_back(p.t, p.d);
      }
    }
  uploadGrowing(ctx_, strokes_, strokes.data(), sizeof(glm::uvec2) * strokes.size(),
                "profile strokes");
  uploadGrowing(ctx_, points_, points.data(), sizeof(glm::vec2) * points.size(), "profile points");
  time.uploadMs = msSince(start);

  // The work bound of all garments together (engine/profile.h): each garment's threshold and
  // marching cubes run over one box, so the envelope a later layer reads is exact all over it.
  // Outside the box the device fields are stale; neither stage reads them there.
  glm::ivec3 boxLo(0), boxHi = grid.dims;
  std::vector<uint32_t> activeBricks;
  if (options.bound) {
    start = Clock::now();
    ProfileBounds bounds = profileBounds(summary_, grid, axes, design, band, prismHost_, -1);
    boxLo = bounds.lo;
    boxHi = bounds.hi;
    // The active bricks (evaluated) and their neighbours (the halo: the cheap values), which
    // hold every node a crossing edge or its gradient stencil can touch (two nodes from an
    // active brick, less than a brick); the rest of the box is cleared to NaN (no surface).
    const glm::ivec3 nb = bounds.bricks;
    for (int bz = 0; bz < nb.z; ++bz)
      for (int by = 0; by < nb.y; ++by)
        for (int bx = 0; bx < nb.x; ++bx) {
          bool active = bounds.brickActive(bx, by, bz), halo = false;
          for (int dz = -1; dz <= 1 && !active && !halo; ++dz)
            for (int dy = -1; dy <= 1 && !halo; ++dy)
              for (int dx = -1; dx <= 1 && !halo; ++dx) {
                glm::ivec3 q(bx + dx, by + dy, bz + dz);
                halo = glm::all(glm::greaterThanEqual(q, glm::ivec3(0))) &&
                       glm::all(glm::lessThan(q, nb)) && bounds.brickActive(q.x, q.y, q.z);
              }
          time.activeBricks += active ? 1u : 0u;
          time.haloBricks += halo ? 1u : 0u;
          if (active || halo)
            activeBricks.push_back(uint32_t(bx) | uint32_t(by) << 10 | uint32_t(bz) << 20 |
                                   (active ? kProfileBrickEvaluate : 0u));
        }
    if (bounds.bricks.x > 1024 || bounds.bricks.y > 1024 || bounds.bricks.z > 1024)
      throw InputError(source + ": grid " + std::to_string(grid.dims.x) + "x" +
                       std::to_string(grid.dims.y) + "x" + std::to_string(grid.dims.z) +
                       " has more than 1024 bricks on an axis, over the GPU brick list's limit");
    uploadGrowing(ctx_, activeBricks_, activeBricks.data(), 4 * activeBricks.size(),
                  "profile active bricks");
    time.uploadMs += msSince(start);
  } else if (!activeBricks_) {
    activeBricks_ = ctx_.createBuffer(16, MemoryKind::DeviceLocal, "profile active bricks (none)");
  }
  const bool boxEmpty = !(boxLo.x < boxHi.x && boxLo.y < boxHi.y && boxLo.z < boxHi.z);

  garments.resize(design.garments.size());
  for (size_t gi = 0; gi < design.garments.size(); ++gi) {
    const GarmentDesign& garment = design.garments[gi];
    ProfilePush push{};
    push.originVoxel = glm::vec4(grid.origin, grid.voxel);
    push.dims = glm::uvec4(glm::uvec3(grid.dims), body_.layersPerSlab);
    push.band = glm::vec4(band.far, band.deep, band.maxD, kClipMarginVoxels * grid.voxel);
    push.blend = glm::vec4(options.blendWidth, options.skirtBlend, design.gap, axes.hipT);
    push.flags = glm::uvec4(garment.mode == LowerMode::Skirt ? 1u : 0u, band.anySkirt ? 1u : 0u,
                            gi > 0 || over ? 1u : 0u, armCount);
    push.strokes = glm::uvec4(ranges[gi][0], ranges[gi][1]);
    push.strokesRight = glm::uvec4(ranges[gi][2], gi + 1 < design.garments.size() ? 1u : 0u, 0u);
    push.box = glm::uvec4(glm::uvec3(boxLo), uint32_t(activeBricks.size()));
    CommandBatch batch(ctx_, 3);
    if (over && gi == 0) {
      // The envelope starts as the ground: a copy on the device (the threshold's stencils reach
      // past the work bound's box, so the whole field).
      batch.beginStage("ground copy");
      for (size_t slab = 0; slab < ground_.buffers.size(); ++slab)
        batch.copy(ground_.buffers[slab], envelope_.buffers[slab], 0, 0,
                   ground_.buffers[slab].size());
      batch.barrier();
      batch.endStage();
    }
    Bindings b = {body_.views(kProfileMaxSlabs),
                  {prism_},
                  {params_},
                  {strokes_},
                  {points_},
                  garment_.views(kProfileMaxSlabs),
                  envelope_.views(kProfileMaxSlabs),
                  {activeBricks_}};
    batch.beginStage("threshold");
    if (!options.bound) {
      batch.dispatch(threshold_, b, push, glm::uvec3(grid.dims));
    } else if (!boxEmpty) {
      // NaN over the box's layers (stale values from earlier builds could make crossings), then
      // the listed bricks.
      const uint64_t layerBytes = 4ull * uint64_t(grid.dims.x) * uint64_t(grid.dims.y);
      for (size_t slab = 0; slab < garment_.buffers.size(); ++slab) {
        const int first = int(slab * garment_.layersPerSlab);
        const int z0 = std::max(boxLo.z, first);
        const int z1 = std::min(boxHi.z, first + int(garment_.layersPerSlab));
        if (z0 < z1)
          batch.fill(garment_.buffers[slab], 0x7fc00000u, uint64_t(z0 - first) * layerBytes,
                     uint64_t(z1 - z0) * layerBytes);
      }
      batch.barrier();
      batch.endStage();
      batch.beginStage("threshold bricks");
      const uint32_t count = uint32_t(activeBricks.size()), perRow = kProfileBricksPerRow;
      const uint32_t brickNodes = kProfileBrickNodes * kProfileBrickNodes;
      batch.dispatch(
          bricks_, b, push,
          glm::uvec3(brickNodes, std::min(count, perRow), (count + perRow - 1) / perRow));
    }
    batch.barrier();
    batch.endStage();
    batch.submit();
    for (const StageTime& t : batch.stageTimes()) {
      time.stages.push_back(t);
      if (t.name != "ground copy")
        time.thresholdMs += t.ms;
    }

    MarchingCubesOptions mc;
    mc.boxMin = boxLo;
    mc.boxMax = boxHi;
    MarchingCubesGpuTimings mcTime;
    IsoSurface surface = mesher_.extract(garment_, mc, &mcTime);
    for (const StageTime& t : mcTime.stages) {
      time.stages.push_back({"marching cubes " + t.name, t.ms});
      time.marchMs += t.ms;
    }
    time.readbackMs += mcTime.readbackMs;

    start = Clock::now();
    ProfileGarment& result = garments[gi];
    result.name = garment.name;
    result.field.grid = grid;
    result.field.values.clear();
    cutProfileOpenings(garment, axes, grid.voxel, options, surface, result);
    time.clipMs += msSince(start);
    if (result.mesh.indices.empty())
      throw InputError(source + ": garment " + std::to_string(gi) + " '" + garment.name +
                       "' makes no surface inside the grid (do its strokes reach the body?)");
  }
  time.wallMs = msSince(buildStart);
}

} // namespace gs::gpu
