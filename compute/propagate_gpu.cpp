// Distance propagation inside the outline on the GPU (Turquin et al. 2004, section 5): the full
// multigrid of engine/propagate.cpp (whose header argues the method) with the same levels,
// smoother, restriction, prolongation and stopping rule, recorded into command buffers.
//
// Split of the work. The hierarchy depends only on the pixel classes: the host builds it once per
// outline (connectivity labelling, coarse classes, stencil weights; linear, cheap next to the
// solve) and uploads it; every solve then runs on the device: import, the full-multigrid pass
// (coarsen the problem, solve the coarsest level, prolong and cycle each level), then up to
// maxCycles V-cycles, and export. Smoothing runs two sweeps per pass (propagate_smooth.comp), each
// pass ping-ponging between two copies of the values with a barrier after it. The convergence test
// runs on the device: after every cycle a one-thread pass sums the cycle's level-0 changes
// (atomicMax slots written by the sweeps and the correction) and sets a flag once the change is
// under the threshold or has stalled; every later pass reads the flag and returns, so no readback
// interrupts a batch. The copy holding the result is then known from the number of cycles run (each
// moves level 0 by its smoothing passes). record() puts every allowed cycle into the caller's
// batch; run() records about as many as the solve will run (the last solve's count) and reads the
// flag back between batches, because on lavapipe a pass that returns at once still costs each
// invocation its start: 16 cycles recorded for 5 run spent a third of the solve on skipped passes.
//
// Smoothing, restriction and prolongation visit only the 8x8 blocks of a level that hold a Free
// pixel, from lists the host builds with the hierarchy (propagate_shared.h says why skipping the
// others is exact): the skirt's front panel at 1 mm has 69% of its blocks listed, the windows of
// its tension 58%, and the propagation takes 30% less time on lavapipe, with the same result bit
// for bit.
//
// The levels of at most kPropagateTailPixels pixels below level 0 take each V-cycle in one
// dispatch (propagate_tail.comp): the same arithmetic in one workgroup, with barriers between
// its steps, instead of four dispatches per level.
//
// The coarsest level (at most 4x4 unless the hierarchy ended early) is swept to its fixed point
// inside one workgroup, with barriers between sweeps: one dispatch instead of up to 400.
//
// Memory: the classes, weights, rhs and both value copies are also texel buffers (R32UI / R32F),
// and the per-pixel passes read them by texel fetches and write them by image stores. lavapipe
// runs a storage-buffer access at a per-lane address lane by lane but a texel fetch as one gather;
// the smoothing sweep's cost on lavapipe is its loads. The sums are unchanged, term for term. The
// price: a hierarchy of more than maxTexelBufferElements / 2 padded pixels (2^26 on lavapipe and
// common GPUs) is refused by createTexelBuffer.
//
// The residual is computed in float from neighbour differences (gs_shared.h propagateResidual):
// the CPU's double residual exists because the mean form cancels; the difference form does not,
// so single precision suffices.
#include "propagate_gpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>

#include "error.h"
#include "shaders/propagate_shared.h"
#include "shared/gs_shared.h"

#include "propagate_check.spv.h"
#include "propagate_coarsen.spv.h"
#include "propagate_coarsest.spv.h"
#include "propagate_export.spv.h"
#include "propagate_import.spv.h"
#include "propagate_prolong.spv.h"
#include "propagate_restrict.spv.h"
#include "propagate_smooth.spv.h"
#include "propagate_tail.spv.h"

namespace gs::gpu {

static_assert(sizeof(PropagatePush) == 64);
static_assert(offsetof(PropagatePush, level) == 0 && offsetof(PropagatePush, coarse) == 16 &&
              offsetof(PropagatePush, select) == 32 && offsetof(PropagatePush, params) == 48);

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

constexpr uint8_t kOutside = 0, kFixed = 1, kFree = 2, kFrozen = 3;

// As engine/propagate.cpp computeWeights: a Free pixel with no in-domain neighbour cannot be
// averaged and is fixed at its current value (`frozen` marks it).
template <typename HostLevel>
void computeWeights(HostLevel& level, uint8_t frozen) {
  const size_t pw = size_t(level.pw);
  const uint8_t* c = level.cls.data();
  for (int j = 0; j < level.h; ++j)
    for (int i = 0; i < level.w; ++i) {
      size_t p = level.at(i, j);
      if (c[p] != kFree)
        continue;
      float edges = float((c[p - 1] != kOutside) + (c[p + 1] != kOutside) +
                          (c[p - pw] != kOutside) + (c[p + pw] != kOutside));
      float corners = float((c[p - pw - 1] != kOutside) + (c[p - pw + 1] != kOutside) +
                            (c[p + pw - 1] != kOutside) + (c[p + pw + 1] != kOutside));
      float inv = shared::propagateInverseWeight(edges, corners);
      if (inv == 0.0f)
        level.cls[p] = frozen;
      level.inverseWeight[p] = inv;
    }
}

ProgramDesc desc(const char* name, const uint32_t* spirv, size_t bytes, uint32_t bindings) {
  ProgramDesc d;
  d.name = name;
  d.spirv = spirv;
  d.spirvBytes = bytes;
  d.bindings.assign(bindings, 1u);
  d.pushConstantBytes = sizeof(PropagatePush);
  return d;
}

// Smoothing passes for `sweeps` sweeps: propagate_smooth.comp runs two per pass, the last pass one
// when the count is odd. Each pass moves the level to the other copy of the values.
int smoothingPasses(int sweeps) {
  return (sweeps + 1) / 2;
}

void checkClasses(const std::vector<uint8_t>& classes, const PixelGrid& grid) {
  if (grid.width < 0 || grid.height < 0)
    throw InputError("propagate: image size " + std::to_string(grid.width) + "x" +
                     std::to_string(grid.height) + " is negative");
  if (classes.size() != grid.pixelCount())
    throw InputError("propagate: " + std::to_string(classes.size()) +
                     " pixel classes, but the grid has " + std::to_string(grid.pixelCount()) +
                     " pixels");
  for (size_t k = 0; k < classes.size(); ++k)
    if (classes[k] > kFree)
      throw InputError("propagate: pixel (" + std::to_string(k % size_t(grid.width)) + ", " +
                       std::to_string(k / size_t(grid.width)) + ") has class " +
                       std::to_string(int(classes[k])) + ", not 0, 1 or 2");
}

} // namespace

// One level's classes, padded by one Outside pixel per side.
struct PropagateGpuSolver::HostLevel {
  int w = 0, h = 0, pw = 0;
  std::vector<uint8_t> cls;
  std::vector<float> inverseWeight;
  size_t at(int i, int j) const { return size_t(i + 1) + size_t(pw) * size_t(j + 1); }
  void allocate(int width, int height) {
    w = width;
    h = height;
    pw = w + 2;
    cls.assign(size_t(pw) * size_t(h + 2), kOutside);
    inverseWeight.assign(cls.size(), 0.0f);
  }
};

PropagateGpuSolver::PropagateGpuSolver(Context& ctx) : ctx_(ctx) {
#define GS_PROGRAM(member, name, Spv, bindings)                                                    \
  member = Program(ctx, desc(name, Spv, sizeof(Spv), bindings))
  GS_PROGRAM(import_, "propagate_import", kPropagateImportSpv, 3);
  GS_PROGRAM(export_, "propagate_export", kPropagateExportSpv, 6);
  GS_PROGRAM(smooth_, "propagate_smooth", kPropagateSmoothSpv, 6);
  GS_PROGRAM(restrict_, "propagate_restrict", kPropagateRestrictSpv, 8);
  GS_PROGRAM(prolong_, "propagate_prolong", kPropagateProlongSpv, 4);
  GS_PROGRAM(coarsen_, "propagate_coarsen", kPropagateCoarsenSpv, 2);
  GS_PROGRAM(coarsest_, "propagate_coarsest", kPropagateCoarsestSpv, 4);
  GS_PROGRAM(check_, "propagate_check", kPropagateCheckSpv, 1);
  GS_PROGRAM(tail_, "propagate_tail", kPropagateTailSpv, 6);
#undef GS_PROGRAM
}

PropagateGpuSolver::~PropagateGpuSolver() = default;

uint32_t PropagateGpuSolver::copyOffset(int level, int copy) const {
  return uint32_t(copy) * total_ + levels_[size_t(level)].base;
}

void PropagateGpuSolver::prepare(const std::vector<uint8_t>& classes, const PixelGrid& grid) {
  checkClasses(classes, grid);
  if (!levels_.empty() && classes == classes_ && grid.width == grid_.width &&
      grid.height == grid_.height)
    return; // same outline: keep the hierarchy
  if (grid.width > 65535 || grid.height > 65535)
    throw InputError("propagate: image " + std::to_string(grid.width) + "x" +
                     std::to_string(grid.height) + " has a side over the GPU limit of 65535");
  if (!host_)
    host_ = std::make_unique<HostScratch>();
  std::vector<HostLevel>& host = host_->levels;
  size_t levelCount = 1;
  if (host.empty())
    host.emplace_back();
  HostLevel& fine = host[0];
  fine.allocate(grid.width, grid.height);
  std::vector<size_t>& free = host_->free;
  free.clear();
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      uint8_t c = classes[grid.index(i, j)];
      fine.cls[fine.at(i, j)] = c;
      if (c == kFree)
        free.push_back(fine.at(i, j));
    }
  // Free pixels 8-connected through Free pixels to a Fixed one; the others are frozen at the mean.
  const long pw = long(fine.pw);
  const long offsets[8] = {-1, 1, -pw, pw, -pw - 1, -pw + 1, pw - 1, pw + 1};
  std::vector<uint8_t>& reached = host_->reached;
  reached.assign(fine.cls.size(), 0);
  std::vector<size_t>& stack = host_->stack;
  stack.clear();
  for (size_t p : free)
    for (long o : offsets)
      if (fine.cls[size_t(long(p) + o)] == kFixed) {
        reached[p] = 1;
        stack.push_back(p);
        break;
      }
  while (!stack.empty()) {
    size_t p = stack.back();
    stack.pop_back();
    for (long o : offsets) {
      size_t q = size_t(long(p) + o);
      if (fine.cls[q] == kFree && !reached[q]) {
        reached[q] = 1;
        stack.push_back(q);
      }
    }
  }
  unconnected_ = 0;
  for (size_t p : free)
    if (!reached[p]) {
      fine.cls[p] = kFrozen;
      ++unconnected_;
    }
  freePixels_ = free.size();
  computeWeights(fine, kFrozen);

  // Coarse levels down to at most 4x4 pixels or until no Free pixel is left; fixed dominates.
  while (std::max(host[levelCount - 1].w, host[levelCount - 1].h) > 4) {
    if (host.size() == levelCount)
      host.emplace_back();
    const HostLevel& f = host[levelCount - 1];
    HostLevel& coarse = host[levelCount];
    coarse.allocate((f.w + 1) / 2, (f.h + 1) / 2);
    bool anyFree = false;
    for (int J = 0; J < coarse.h; ++J)
      for (int I = 0; I < coarse.w; ++I) {
        bool fixed = false, freePixel = false;
        for (int dj = 0; dj < 2; ++dj)
          for (int di = 0; di < 2; ++di) {
            int i = 2 * I + di, j = 2 * J + dj;
            if (i >= f.w || j >= f.h)
              continue;
            uint8_t c = f.cls[f.at(i, j)];
            fixed = fixed || c == kFixed || c == kFrozen;
            freePixel = freePixel || c == kFree;
          }
        coarse.cls[coarse.at(I, J)] = fixed ? kFixed : freePixel ? kFree : kOutside;
      }
    computeWeights(coarse, kFixed);
    for (uint8_t c : coarse.cls)
      anyFree = anyFree || c == kFree;
    if (!anyFree)
      break;
    ++levelCount;
  }

  levels_.clear();
  total_ = 0;
  const double finest = std::max(1.0, double(grid.width) * double(grid.height));
  for (size_t k = 0; k < levelCount; ++k) {
    const HostLevel& h = host[k];
    Level l;
    l.w = h.w;
    l.h = h.h;
    l.pw = h.pw;
    l.base = total_;
    l.cost = double(h.w) * double(h.h) / finest;
    total_ += uint32_t(h.cls.size());
    levels_.push_back(l);
  }
  std::vector<uint32_t>& cls = host_->cls;
  std::vector<float>& inverseWeight = host_->inverseWeight;
  cls.resize(total_);
  inverseWeight.resize(total_);
  for (size_t l = 0; l < levelCount; ++l) {
    std::copy(host[l].cls.begin(), host[l].cls.end(), cls.begin() + levels_[l].base);
    std::copy(host[l].inverseWeight.begin(), host[l].inverseWeight.end(),
              inverseWeight.begin() + levels_[l].base);
  }
  // Per level, the blocks that hold a Free pixel (or a Frozen one: only level 0 has those), padded
  // to whole workgroups.
  std::vector<uint32_t>& blocks = host_->blocks;
  blocks.clear();
  for (size_t l = 0; l < levelCount; ++l) {
    const HostLevel& h = host[l];
    const int b = int(kPropagateBlock);
    levels_[l].blockList = uint32_t(blocks.size());
    for (int j0 = 0; j0 < h.h; j0 += b)
      for (int i0 = 0; i0 < h.w; i0 += b) {
        bool anyFree = false;
        for (int j = j0; j < std::min(j0 + b, h.h) && !anyFree; ++j)
          for (int i = i0; i < std::min(i0 + b, h.w) && !anyFree; ++i)
            anyFree = h.cls[h.at(i, j)] == kFree || h.cls[h.at(i, j)] == kFrozen;
        if (anyFree)
          blocks.push_back(uint32_t(i0 / b) | uint32_t(j0 / b) << 16);
      }
    while (blocks.size() % kPropagateListThreads != 0)
      blocks.push_back(kPropagateNoBlock);
    levels_[l].blockSlots = uint32_t(blocks.size()) - levels_[l].blockList;
  }
  if (blocks.empty())
    blocks.push_back(kPropagateNoBlock);
  // The smoothing, restriction and prolongation read these (and write the values and rhs) as
  // texels: propagate_smooth.comp says why.
  // Kept from outline to outline, grown only: on lavapipe device memory is host memory, and fresh
  // pages fault in while the passes first touch them (the skirt at 1 mm regenerated about 60 ms
  // slower when every outline got new buffers).
  const uint64_t pixelBytes = 4 * uint64_t(total_);
  ensureTexelBuffer(ctx_, cls_, pixelBytes, "propagate classes", VK_FORMAT_R32_UINT);
  ensureTexelBuffer(ctx_, inverseWeight_, pixelBytes, "propagate weights", VK_FORMAT_R32_SFLOAT);
  ensureTexelBuffer(ctx_, rhs_, pixelBytes, "propagate rhs", VK_FORMAT_R32_SFLOAT);
  ensureTexelBuffer(ctx_, values_, 2 * pixelBytes, "propagate values", VK_FORMAT_R32_SFLOAT);
  std::vector<glm::uvec4> table;
  for (const Level& v : levels_)
    table.emplace_back(uint32_t(v.w), uint32_t(v.h), uint32_t(v.pw), v.base);
  if (!levelTable_ || levelTable_.size() < 16 * uint64_t(table.size()))
    levelTable_ =
        ctx_.createBuffer(16 * uint64_t(table.size()), MemoryKind::DeviceLocal, "propagate levels");
  ctx_.upload(levelTable_, table.data(), 16 * uint64_t(table.size()));
  ensureTexelBuffer(ctx_, blocks_, 4 * uint64_t(blocks.size()), "propagate blocks",
                    VK_FORMAT_R32_UINT);
  ctx_.upload(blocks_, blocks.data(), 4 * uint64_t(blocks.size()));
  ctx_.upload(cls_, cls.data(), pixelBytes);
  ctx_.upload(inverseWeight_, inverseWeight.data(), pixelBytes);
  classes_ = classes;
  grid_ = grid;
}

int PropagateGpuSolver::plan(float scale, const PropagateGpuOptions& options) {
  if (levels_.empty())
    throw InputError("propagate: record() before prepare()");
  const PropagateOptions& solve = options.solve;
  if (!(solve.damping > 0.0f && solve.damping <= 1.0f))
    throw InputError("propagate: damping " + std::to_string(solve.damping) + " is outside (0, 1]");
  const int L = int(levels_.size());
  preSmooth_ = std::max(0, solve.preSmooth);
  postSmooth_ = std::max(0, solve.postSmooth);
  slotsPerCycle_ = preSmooth_ + 1 + postSmooth_;
  singleLevel_ = L == 1;
  // Cycles after the full-multigrid one, within both caps.
  double cycleCost = 0.0;
  for (int l = 0; l + 1 < L; ++l)
    cycleCost += levels_[size_t(l)].cost * double(preSmooth_ + postSmooth_ + 2);
  int cycles = std::max(0, options.maxCycles);
  if (cycleCost > 0.0)
    cycles = int(std::min<double>(
        cycles, std::max(0.0, double(solve.maxSweepEquivalents) / cycleCost - 1.0)));
  const bool nothingToSolve = freePixels_ == unconnected_;
  if (nothingToSolve || singleLevel_)
    cycles = 0;
  recordedCycles_ = nothingToSolve ? -1 : cycles;
  const uint32_t slots = kPropagateFirstSlot + uint32_t(slotsPerCycle_) * uint32_t(cycles + 1);
  if (!stats_ || stats_.size() < 4 * uint64_t(slots))
    stats_ = ctx_.createBuffer(4 * uint64_t(slots), MemoryKind::DeviceLocal, "propagate stats");

  scale_ = solve.scale > 0.0f ? solve.scale : scale;
  threshold_ = solve.tolerance * scale_;
  damping_ = solve.damping;
  coarsestSweeps_ = std::max(1, options.coarsestSweeps);
  nothingToSolve_ = nothingToSolve;
  // The first level below level 0 small enough for one workgroup's V-cycle, if one lies above
  // the coarsest.
  tailLevel_ = 0;
  for (int l = 1; l + 2 <= L && tailLevel_ == 0; ++l)
    if (double(levels_[size_t(l)].w) * double(levels_[size_t(l)].h) <=
        double(std::max(0, options.tailPixels)))
      tailLevel_ = l;
  cur_.assign(size_t(L), 0);
  return cycles;
}

void PropagateGpuSolver::recordPasses(CommandBatch& batch, const Buffer& image, float offset,
                                      bool setup, int firstCycle, int lastCycle) {
  const int L = int(levels_.size());
  const float threshold = threshold_;
  std::vector<int>& cur = cur_;
  auto levelVec = [&](int l) {
    const Level& v = levels_[size_t(l)];
    return glm::uvec4(uint32_t(v.w), uint32_t(v.h), uint32_t(v.pw), v.base);
  };
  const glm::uvec3 fine(uint32_t(levels_[0].w), uint32_t(levels_[0].h), 1);
  auto threadsOf = [&](int l) {
    return glm::uvec3(uint32_t(levels_[size_t(l)].w), uint32_t(levels_[size_t(l)].h), 1);
  };
  // Smoothing, restriction and prolongation: an invocation per listed block of the (fine) level.
  auto listed = [&](int l) { return glm::uvec3(levels_[size_t(l)].blockSlots, 1, 1); };
  const Bindings smoothBindings = {{values_}, {inverseWeight_}, {rhs_}, {stats_}};
  const Bindings sweepBindings = {{values_}, {inverseWeight_}, {rhs_},
                                  {stats_},  {values_},        {blocks_}};

  // `count` sweeps in smoothingPasses(count) dispatches.
  auto smooth = [&](int l, int count, uint32_t firstSlot) {
    for (int pass = 0; pass < smoothingPasses(count); ++pass) {
      const int s = 2 * pass; // the pass's first sweep
      const uint32_t sweeps = count - s >= 2 ? 2u : 1u;
      PropagatePush push{};
      push.level = levelVec(l);
      push.coarse = glm::uvec4(sweeps, levels_[size_t(l)].blockList, 0, 0);
      push.select = glm::uvec4(copyOffset(l, cur[size_t(l)]), copyOffset(l, 1 - cur[size_t(l)]),
                               l > 0 ? 1u : 0u,
                               firstSlot == kPropagateNoSlot ? firstSlot : firstSlot + uint32_t(s));
      push.params = glm::vec4(damping_, 0.0f, 0.0f, 0.0f);
      batch.dispatch(smooth_, sweepBindings, push, listed(l));
      batch.barrier();
      cur[size_t(l)] = 1 - cur[size_t(l)];
    }
  };
  auto coarsest = [&](int l) {
    PropagatePush push{};
    push.level = levelVec(l);
    push.select = glm::uvec4(copyOffset(l, cur[size_t(l)]), copyOffset(l, 1 - cur[size_t(l)]), 0,
                             kPropagateNoSlot);
    push.params = glm::vec4(damping_, 0.0f, 0.0f, float(coarsestSweeps_));
    batch.dispatch(coarsest_, smoothBindings, push, glm::uvec3(kPropagateCoarsestThreads, 1, 1));
    batch.barrier();
  };
  auto prolong = [&](int l, bool add, uint32_t slot) {
    PropagatePush push{};
    push.level = levelVec(l);
    push.coarse = levelVec(l + 1);
    push.select = glm::uvec4(copyOffset(l, cur[size_t(l)]), levels_[size_t(l)].blockList,
                             copyOffset(l + 1, cur[size_t(l) + 1]), slot);
    push.params = glm::vec4(0.0f, 0.0f, add ? 1.0f : 0.0f, 0.0f);
    batch.dispatch(prolong_, {{values_}, {cls_}, {stats_}, {blocks_}}, push, listed(l));
    batch.barrier();
  };
  // One V-cycle on level l; `cycle` >= 0 gives level 0's measurements their slots.
  // A V-cycle on level tailLevel_ or coarser, in one dispatch (propagate_tail.comp): it leaves
  // each level's values in the copy the passes below would (every sweep flips a level's copy).
  auto tail = [&](int l) {
    uint32_t mask = 0;
    for (int k = l; k < L; ++k)
      mask |= uint32_t(cur[size_t(k)]) << k;
    PropagatePush push{};
    push.level = glm::uvec4(uint32_t(l), uint32_t(L), mask, 0);
    push.coarse = glm::uvec4(uint32_t(preSmooth_), uint32_t(postSmooth_), total_, 0);
    push.params = glm::vec4(damping_, float(coarsestSweeps_), 0.0f, 0.0f);
    batch.dispatch(tail_, {{values_}, {cls_}, {inverseWeight_}, {rhs_}, {stats_}, {levelTable_}},
                   push, glm::uvec3(kPropagateTailThreads, 1, 1));
    batch.barrier();
    for (int k = l; k + 1 < L; ++k)
      cur[size_t(k)] ^= (preSmooth_ + postSmooth_) & 1;
  };
  auto vCycle = [&](auto& self, int l, int cycle) -> void {
    if (l + 1 == L) {
      coarsest(l);
      return;
    }
    if (tailLevel_ > 0 && l >= tailLevel_) {
      tail(l);
      return;
    }
    const uint32_t first =
        cycle >= 0 ? kPropagateFirstSlot + uint32_t(cycle * slotsPerCycle_) : kPropagateNoSlot;
    auto slot = [&](int k) { return first == kPropagateNoSlot ? first : first + uint32_t(k); };
    smooth(l, preSmooth_, slot(0));
    PropagatePush push{};
    push.level = levelVec(l);
    push.coarse = levelVec(l + 1);
    push.select = glm::uvec4(copyOffset(l, cur[size_t(l)]), l > 0 ? 1u : 0u,
                             copyOffset(l + 1, cur[size_t(l) + 1]), levels_[size_t(l)].blockList);
    batch.dispatch(
        restrict_,
        {{values_}, {cls_}, {inverseWeight_}, {rhs_}, {stats_}, {values_}, {rhs_}, {blocks_}}, push,
        listed(l));
    batch.barrier();
    self(self, l + 1, -1);
    prolong(l, true, slot(preSmooth_));
    smooth(l, postSmooth_, slot(preSmooth_ + 1));
  };
  auto check = [&](int cycle) {
    PropagatePush push{};
    push.level = glm::uvec4(kPropagateFirstSlot + uint32_t(cycle * slotsPerCycle_),
                            uint32_t(slotsPerCycle_), 0, 0);
    push.params = glm::vec4(threshold, 0.0f, 0.0f, 0.0f);
    batch.dispatch(check_, {{stats_}}, push, glm::uvec3(1));
    batch.barrier();
  };

  batch.beginStage("propagate");
  if (!setup) { // continuing: the export below measures the residual afresh
    batch.fill(stats_, 0u, 4 * kPropagateResidual, 4);
    batch.barrier();
  }
  if (setup) {
    batch.fill(values_, 0u, 0, 8 * uint64_t(total_));
    batch.fill(rhs_, 0u, 0, 4 * uint64_t(total_));
    batch.fill(stats_, 0u);
    batch.barrier();
    PropagatePush push{};
    push.level = levelVec(0);
    push.select = glm::uvec4(copyOffset(0, 0), copyOffset(0, 1), 0, kPropagateNoSlot);
    push.params = glm::vec4(0.0f, offset, 0.0f, 0.0f);
    batch.dispatch(import_, {{image}, {cls_}, {values_}}, push, fine);
    batch.barrier();
  }
  if (setup && !nothingToSolve_) {
    // Full multigrid: the problem restricted level by level, the coarsest solved, then each
    // finer level started from the one below and given one V-cycle.
    for (int l = 0; l + 1 < L; ++l) {
      PropagatePush push{};
      push.level = levelVec(l);
      push.coarse = levelVec(l + 1);
      push.select = glm::uvec4(copyOffset(l, 0), copyOffset(l + 1, 1), copyOffset(l + 1, 0),
                               kPropagateNoSlot);
      batch.dispatch(coarsen_, {{values_}, {cls_}}, push, threadsOf(l + 1));
      batch.barrier();
    }
    coarsest(L - 1);
    for (int l = L - 2; l >= 0; --l) {
      prolong(l, false, kPropagateNoSlot);
      // Level l + 1 now holds corrections: its pixels that are not Free are 0 in both copies.
      const Level& coarse = levels_[size_t(l) + 1];
      const uint64_t bytes = 4 * uint64_t(coarse.pw) * uint64_t(coarse.h + 2);
      batch.fill(values_, 0u, 4 * uint64_t(copyOffset(l + 1, 0)), bytes);
      batch.fill(values_, 0u, 4 * uint64_t(copyOffset(l + 1, 1)), bytes);
      batch.barrier();
      vCycle(vCycle, l, l == 0 ? 0 : -1);
    }
    if (L > 1)
      check(0);
  }
  if (setup)
    copyAfterFirst_ = cur[0];
  for (int c = firstCycle; c <= lastCycle; ++c) {
    vCycle(vCycle, 0, c);
    check(c);
  }
  {
    PropagatePush push{};
    push.level = levelVec(0);
    push.coarse = glm::uvec4(total_, 0, 0, 0);
    // Each smoothing pass moves level 0 to the other copy (the correction is in place).
    const int flipsPerCycle = smoothingPasses(preSmooth_) + smoothingPasses(postSmooth_);
    push.select = glm::uvec4(uint32_t(copyAfterFirst_), uint32_t(flipsPerCycle & 1),
                             levels_[0].blockList, kPropagateNoSlot);
    push.params = glm::vec4(0.0f, offset, 0.0f, 0.0f);
    batch.dispatch(export_, {{image}, {cls_}, {values_}, {inverseWeight_}, {stats_}, {blocks_}},
                   push, listed(0));
    batch.barrier();
  }
  batch.endStage();
}

void PropagateGpuSolver::record(CommandBatch& batch, const Buffer& image, float offset, float scale,
                                const PropagateGpuOptions& options) {
  const int cycles = plan(scale, options);
  recordPasses(batch, image, offset, true, 1, cycles);
}

void PropagateGpuSolver::run(const Buffer& image, float offset, float scale,
                             const PropagateGpuOptions& options, std::vector<StageTime>& stages) {
  const int cycles = plan(scale, options);
  // The first batch guesses the cycles the solve needs from the last solve's count: a cycle
  // recorded after convergence still costs every pass a dispatch that returns at once, which on
  // lavapipe is about a sweep's time at the finest level; a guess too low costs one more submit.
  int recorded = 0, target = std::min(cycles, std::max(1, lastCycles_));
  bool setup = true;
  for (;;) {
    CommandBatch batch(ctx_, 1);
    recordPasses(batch, image, offset, setup, recorded + 1, target);
    recorded = target;
    batch.submit();
    for (const StageTime& s : batch.stageTimes())
      stages.push_back(s);
    uint32_t words[kPropagateFirstSlot] = {};
    ctx_.readback(stats_, words, sizeof words);
    // Cycles checked after the full-multigrid one (that one counts when there is a hierarchy).
    const int checked = int(words[kPropagateCycles]) - (singleLevel_ || nothingToSolve_ ? 0 : 1);
    if (words[kPropagateDone] != 0u || recorded >= cycles) {
      lastCycles_ = std::max(1, checked);
      return;
    }
    setup = false;
    target = std::min(cycles, recorded + 2);
  }
}

PropagateStats PropagateGpuSolver::stats() const {
  PropagateStats stats;
  stats.freePixels = freePixels_;
  stats.unconnectedPixels = unconnected_;
  stats.scale = scale_;
  if (!stats_)
    return stats;
  std::vector<uint32_t> words(kPropagateFirstSlot);
  ctx_.readback(stats_, words.data(), 4 * words.size());
  auto asFloat = [](uint32_t u) {
    float f;
    std::memcpy(&f, &u, 4);
    return f;
  };
  stats.residual = asFloat(words[kPropagateResidual]);
  stats.sweepEquivalents = 2.0;              // labelling, final residual
  if (recordedCycles_ < 0 || singleLevel_) { // nothing to solve, or the coarsest was all
    stats.converged = true;
    stats.sweepEquivalents += double(words[kPropagateCoarsestSweeps]) * levels_.back().cost;
    return stats;
  }
  const int L = int(levels_.size());
  const int sweeps = preSmooth_ + postSmooth_;
  stats.cycles = int(words[kPropagateCycles]);
  stats.fineSweeps = stats.cycles * sweeps;
  stats.lastChange = asFloat(words[kPropagateLastChange]);
  stats.converged = words[kPropagateConverged] != 0;
  // Set-up (coarsening, prolongation per level) and every V-cycle's passes, as the CPU counts.
  auto cycleCost = [&](int from) {
    double c = 0.0;
    for (int l = from; l + 1 < L; ++l)
      c += levels_[size_t(l)].cost * double(sweeps + 2);
    return c;
  };
  for (int l = 0; l + 1 < L; ++l)
    stats.sweepEquivalents += 2.0 * levels_[size_t(l)].cost + cycleCost(l);
  stats.sweepEquivalents += double(std::max(stats.cycles - 1, 0)) * cycleCost(0);
  stats.sweepEquivalents += double(words[kPropagateCoarsestSweeps]) * levels_.back().cost;
  return stats;
}

PropagateStats PropagateGpuSolver::solve(Image& values, const std::vector<uint8_t>& classes,
                                         const PropagateGpuOptions& options,
                                         PropagateGpuTimings* timings) {
  Clock::time_point wallStart = Clock::now();
  const PixelGrid& grid = values.grid;
  if (values.values.size() != grid.pixelCount())
    throw InputError("propagate: image has " + std::to_string(values.values.size()) +
                     " values, but its grid has " + std::to_string(grid.pixelCount()) + " pixels");
  checkClasses(classes, grid);
  double sum = 0.0;
  size_t fixedCount = 0;
  float lo = INFINITY, hi = -INFINITY;
  for (size_t k = 0; k < classes.size(); ++k)
    if (classes[k] == kFixed) {
      float v = values.values[k];
      if (!std::isfinite(v))
        throw InputError("propagate: fixed pixel (" + std::to_string(k % size_t(grid.width)) +
                         ", " + std::to_string(k / size_t(grid.width)) + ") has value " +
                         std::to_string(v));
      sum += v;
      ++fixedCount;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  const float mean = fixedCount ? float(sum / double(fixedCount)) : 0.0f;
  const float scale = fixedCount && hi > lo ? hi - lo : 1.0f;
  if (grid.pixelCount() == 0) {
    PropagateStats empty;
    empty.converged = true;
    return empty;
  }
  Clock::time_point prepareStart = Clock::now();
  prepare(classes, grid);
  double prepareMs = msSince(prepareStart);

  Clock::time_point uploadStart = Clock::now();
  if (!image_ || image_.size() != 4 * grid.pixelCount())
    image_ = ctx_.createTexelBuffer(4 * grid.pixelCount(), MemoryKind::DeviceLocal,
                                    "propagate image", VK_FORMAT_R32_SFLOAT);
  ctx_.upload(image_, values.values.data(), image_.size());
  double uploadMs = msSince(uploadStart);
  std::vector<StageTime> stages;
  run(image_, mean, scale, options, stages);
  Clock::time_point readbackStart = Clock::now();
  ctx_.readback(image_, values.values.data(), image_.size());
  PropagateStats stats = this->stats();
  if (fixedCount == 0) // the CPU sets Free pixels to 0 (the mean of no values)
    for (size_t k = 0; k < classes.size(); ++k)
      if (classes[k] == kFree)
        values.values[k] = 0.0f;
  if (timings) {
    timings->stages = stages;
    timings->prepareMs = prepareMs;
    timings->uploadMs = uploadMs;
    timings->readbackMs = msSince(readbackStart);
    timings->levels = uint32_t(levels_.size());
    timings->wallMs = msSince(wallStart);
  }
  return stats;
}

PropagateStats propagateGpu(Context& ctx, Image& values, const std::vector<uint8_t>& classes,
                            const PropagateGpuOptions& options) {
  PropagateGpuSolver solver(ctx);
  return solver.solve(values, classes, options);
}

} // namespace gs::gpu
