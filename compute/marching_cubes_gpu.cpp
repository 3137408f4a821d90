// GPU marching cubes in two submissions: classify nodes into below/defined bit words of 32 nodes,
// count the vertices and triangles of every word and prefix-sum them (three small scan dispatches
// over blocks of words), read back the two totals to size the outputs exactly, then emit,
// skipping empty words. The word logic is the CPU's (engine/shared/marching_cubes_words.h) and
// words are numbered in node order, which is what makes the output (the whole mesh) the CPU's.
#include "marching_cubes_gpu.h"

#include <chrono>
#include <cstddef>
#include <cstring>
#include <string>

#include <glm/common.hpp>

#include "error.h"
#include "marching_cubes_table.h"
#include "shaders/marching_cubes_shared.h"
#include "shared/marching_cubes_words.h"

#include "marching_cubes.spv.h"

namespace gs::gpu {

using shared::kMcWordBits;

static_assert(sizeof(MarchingCubesPush) == 96);
static_assert(offsetof(MarchingCubesPush, dims) == 16 &&
              offsetof(MarchingCubesPush, counts) == 32 && offsetof(MarchingCubesPush, iso) == 48 &&
              offsetof(MarchingCubesPush, boxMin) == 64 &&
              offsetof(MarchingCubesPush, boxDims) == 80);

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The case table packed for the shader: 16 bytes a case (marching_cubes_shared.h).
std::vector<uint32_t> packCaseTable() {
  static_assert(3 * mc::kMaxTriangles <= 15);
  std::vector<uint32_t> words(4 * mc::kCases, 0);
  for (int c = 0; c < mc::kCases; ++c) {
    uint8_t bytes[16];
    std::memset(bytes, 0xff, sizeof bytes);
    for (int s = 0; s < 3 * mc::kCaseTable.triangleCount[c]; ++s)
      bytes[s] = uint8_t(mc::kCaseTable.triangles[c][s]);
    bytes[15] = mc::kCaseTable.triangleCount[c];
    std::memcpy(&words[4 * c], bytes, sizeof bytes);
  }
  return words;
}

Program makeProgram(Context& ctx, uint32_t mode, const char* name, bool oneSlab = false) {
  ProgramDesc d;
  d.name = name;
  d.spirv = kMarchingCubesSpv;
  d.spirvBytes = sizeof(kMarchingCubesSpv);
  d.bindings = {kMarchingCubesMaxSlabs, 1, 1, 1, 1, 1, 1, 1, 1};
  d.pushConstantBytes = sizeof(MarchingCubesPush);
  d.specialization = {mode, oneSlab ? 1u : 0u};
  return Program(ctx, d);
}

} // namespace

MarchingCubesGpu::MarchingCubesGpu(Context& ctx)
    : ctx_(ctx), classify_(makeProgram(ctx, kMarchingCubesClassify, "marching cubes classify")),
      count_(makeProgram(ctx, kMarchingCubesCount, "marching cubes count")),
      sumBlocks_(makeProgram(ctx, kMarchingCubesSumBlocks, "marching cubes sum blocks")),
      scanBlocks_(makeProgram(ctx, kMarchingCubesScanBlocks, "marching cubes scan blocks")),
      scanWords_(makeProgram(ctx, kMarchingCubesScanWords, "marching cubes scan words")),
      emit_(makeProgram(ctx, kMarchingCubesEmit, "marching cubes emit")),
      classifyOneSlab_(
          makeProgram(ctx, kMarchingCubesClassify, "marching cubes classify (one slab)", true)),
      emitOneSlab_(makeProgram(ctx, kMarchingCubesEmit, "marching cubes emit (one slab)", true)) {
  std::vector<uint32_t> table = packCaseTable();
  table_ = ctx.createBuffer(4 * table.size(), MemoryKind::DeviceLocal, "marching cubes table");
  ctx.upload(table_, table.data(), 4 * table.size());
  dummy_ = ctx.createBuffer(16, MemoryKind::DeviceLocal, "marching cubes unused output");
}

void MarchingCubesGpu::setField(const ScalarField& field, uint64_t maxBindingBytes) {
  const glm::ivec3 dims = field.grid.dims;
  if (dims.x < 2 || dims.y < 2 || dims.z < 2)
    throw InputError("marching cubes: grid " + std::to_string(dims.x) + "x" +
                     std::to_string(dims.y) + "x" + std::to_string(dims.z) +
                     " needs at least 2 samples on every axis");
  if (uint64_t((dims.x + kMcWordBits - 1) / kMcWordBits) * uint64_t(dims.y) > 65535ull * 64 ||
      dims.z > 65535)
    throw InputError("marching cubes: grid " + std::to_string(dims.x) + "x" +
                     std::to_string(dims.y) + "x" + std::to_string(dims.z) +
                     " passes the GPU dispatch limits");
  uploadFieldSlabs(ctx_, field, kMarchingCubesMaxSlabs, maxBindingBytes, "marching cubes", slabs_);
}

IsoSurface MarchingCubesGpu::extract(const ScalarField& field, const MarchingCubesOptions& options,
                                     MarchingCubesGpuTimings* timings) {
  Clock::time_point start = Clock::now();
  setField(field);
  double uploadMs = msSince(start);
  IsoSurface surface = extract(options, timings);
  if (timings) {
    timings->uploadMs = uploadMs;
    timings->wallMs = msSince(start);
  }
  return surface;
}

IsoSurface MarchingCubesGpu::extract(const MarchingCubesOptions& options,
                                     MarchingCubesGpuTimings* timings) {
  if (slabs_.empty())
    throw InputError("marching cubes: extract() before setField()");
  return extract(slabs_, options, timings);
}

IsoSurface MarchingCubesGpu::extract(const FieldSlabs& fieldSlabs,
                                     const MarchingCubesOptions& options,
                                     MarchingCubesGpuTimings* timings) {
  Clock::time_point start = Clock::now();
  if (fieldSlabs.empty())
    throw InputError("marching cubes: the device field has no slabs");
  const GridSpec& grid = fieldSlabs.grid;
  if (uint64_t((grid.dims.x + kMcWordBits - 1) / kMcWordBits) * uint64_t(grid.dims.y) >
          65535ull * 64 ||
      grid.dims.z > 65535)
    throw InputError("marching cubes: grid " + std::to_string(grid.dims.x) + "x" +
                     std::to_string(grid.dims.y) + "x" + std::to_string(grid.dims.z) +
                     " passes the GPU dispatch limits");
  // The box meshed (engine/marching_cubes.h): rows and words are the box's.
  const glm::ivec3 boxMin = glm::clamp(options.boxMin, glm::ivec3(0), grid.dims);
  const glm::ivec3 box = glm::clamp(options.boxMax, boxMin, grid.dims) - boxMin;
  if (box.x <= 0 || box.y <= 0 || box.z <= 0) {
    if (timings) {
      *timings = {};
      timings->slabs = uint32_t(fieldSlabs.buffers.size());
    }
    return {};
  }
  const uint32_t wordsPerRow = (uint32_t(box.x) + kMcWordBits - 1) / kMcWordBits;
  const uint64_t words = uint64_t(wordsPerRow) * uint32_t(box.y) * uint32_t(box.z);
  const uint32_t blockCount =
      uint32_t((words + kMarchingCubesScanBlock - 1) / kMarchingCubesScanBlock);
  if (8 * words > ctx_.device().maxStorageBufferRange)
    throw InputError("marching cubes: grid " + std::to_string(grid.dims.x) + "x" +
                     std::to_string(grid.dims.y) + "x" + std::to_string(grid.dims.z) + " needs " +
                     std::to_string(8 * words) + "-byte word buffers, over the binding limit of " +
                     std::to_string(ctx_.device().maxStorageBufferRange));
  if (!wordCounts_ || wordCounts_.size() < 8 * words) {
    words_ = ctx_.createBuffer(8 * words, MemoryKind::DeviceLocal, "marching cubes words");
    wordCounts_ =
        ctx_.createBuffer(8 * words, MemoryKind::DeviceLocal, "marching cubes word counts");
    wordStarts_ =
        ctx_.createBuffer(8 * words, MemoryKind::DeviceLocal, "marching cubes word starts");
    blocks_ = ctx_.createBuffer(8ull * (blockCount + 1), MemoryKind::DeviceLocal,
                                "marching cubes blocks");
  }
  MarchingCubesPush push{};
  push.originVoxel = glm::vec4(grid.origin, grid.voxel);
  push.dims = glm::uvec4(glm::uvec3(grid.dims), fieldSlabs.layersPerSlab);
  push.counts = glm::uvec4(uint32_t(words), blockCount, options.normals ? 1u : 0u, wordsPerRow);
  push.iso = glm::vec4(options.isoValue, 0.0f, 0.0f, 0.0f);
  push.boxMin = glm::uvec4(glm::uvec3(boxMin), 0u);
  push.boxDims = glm::uvec4(glm::uvec3(box), 0u);
  const std::vector<BufferView> field = fieldSlabs.views(kMarchingCubesMaxSlabs);
  const glm::uvec3 wordThreads(wordsPerRow * uint32_t(box.y), uint32_t(box.z), 1);
  const bool oneSlab = fieldSlabs.buffers.size() == 1;
  const Program& classify = oneSlab ? classifyOneSlab_ : classify_;
  const Program& emit = oneSlab ? emitOneSlab_ : emit_;

  CommandBatch countBatch(ctx_, 1);
  {
    Bindings b = {field,    {table_}, {wordCounts_}, {wordStarts_}, {blocks_},
                  {dummy_}, {dummy_}, {dummy_},      {words_}};
    countBatch.beginStage("classify + count + scan");
    countBatch.dispatch(classify, b, push, wordThreads);
    countBatch.barrier();
    countBatch.dispatch(count_, b, push, wordThreads);
    countBatch.barrier();
    countBatch.dispatch(sumBlocks_, b, push, glm::uvec3(blockCount, 1, 1));
    countBatch.barrier();
    countBatch.dispatch(scanBlocks_, b, push, glm::uvec3(1, 1, 1));
    countBatch.barrier();
    countBatch.dispatch(scanWords_, b, push, glm::uvec3(blockCount, 1, 1));
    countBatch.barrier();
    countBatch.endStage();
  }
  countBatch.submit();
  Clock::time_point readStart = Clock::now();
  uint32_t totals[2] = {0, 0};
  ctx_.readback(blocks_, totals, sizeof totals, 8ull * blockCount);
  double readbackMs = msSince(readStart);
  const uint64_t vertices = totals[0], triangles = totals[1];

  const uint64_t limit = ctx_.device().maxStorageBufferRange;
  auto sized = [&](Buffer& buffer, uint64_t bytes, const char* what) {
    if (bytes > limit)
      throw InputError("marching cubes: the " + std::string(what) + " need " +
                       std::to_string(bytes) + " bytes, over the device's binding limit of " +
                       std::to_string(limit) + "; use a coarser voxel");
    bytes = std::max<uint64_t>(bytes, 16);
    if (!buffer || buffer.size() < bytes)
      buffer =
          ctx_.createBuffer(bytes, MemoryKind::DeviceLocal, std::string("marching cubes ") + what);
  };
  sized(positions_, 12 * vertices, "positions");
  if (options.normals)
    sized(normals_, 12 * vertices, "normals");
  sized(indices_, 12 * triangles, "indices");

  IsoSurface surface;
  std::vector<StageTime> stages = countBatch.stageTimes();
  if (vertices > 0) {
    CommandBatch emitBatch(ctx_, 1);
    Bindings b = {field,
                  {table_},
                  {wordCounts_},
                  {wordStarts_},
                  {blocks_},
                  {positions_},
                  {options.normals ? normals_ : dummy_},
                  {indices_},
                  {words_}};
    emitBatch.beginStage("emit");
    emitBatch.dispatch(emit, b, push, wordThreads);
    emitBatch.barrier();
    emitBatch.endStage();
    emitBatch.submit();
    for (const StageTime& t : emitBatch.stageTimes())
      stages.push_back(t);
    readStart = Clock::now();
    surface.mesh.positions.resize(vertices);
    surface.mesh.indices.resize(3 * triangles);
    ctx_.readback(positions_, surface.mesh.positions.data(), 12 * vertices);
    if (triangles)
      ctx_.readback(indices_, surface.mesh.indices.data(), 12 * triangles);
    if (options.normals) {
      surface.normals.resize(vertices);
      ctx_.readback(normals_, surface.normals.data(), 12 * vertices);
    }
    readbackMs += msSince(readStart);
  }
  if (timings) {
    timings->stages = stages;
    timings->readbackMs = readbackMs;
    timings->uploadMs = 0.0;
    timings->slabs = uint32_t(fieldSlabs.buffers.size());
    timings->wallMs = msSince(start);
  }
  return surface;
}

} // namespace gs::gpu
