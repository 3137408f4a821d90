// Plain Jacobi sweeps over a whole level inside one workgroup, for propagate_coarsest.comp and
// propagate_tail.comp. The includer declares the storage buffers `values`, `inverseWeight` and
// `rhs` (propagate_shared.h layouts) and the shared uint `changed`. Copy offsets are such that
// pixel p (padded index, level base included) of a copy is values[offset + p].
#ifndef GS_PROPAGATE_SWEEP_GLSL
#define GS_PROPAGATE_SWEEP_GLSL

void workgroupSync() {
  memoryBarrierBuffer();
  memoryBarrierShared();
  barrier();
}

// One sweep of level lv from copy src to dst (propagate_smooth.comp's update); true when this
// invocation changed a pixel. The workgroup is synchronised after it.
bool sweepLevel(uvec4 lv, uint src, uint dst, float damping) {
  const uint w = lv.x, n = lv.x * lv.y, pw = lv.z;
  bool moved = false;
  for (uint q = gl_LocalInvocationID.x; q < n; q += gl_WorkGroupSize.x) {
    uint p = padded(lv, int(q % w), int(q / w)), s = src + p;
    float edges = propagateEdgeSum(values[s - 1u], values[s + 1u], values[s - pw], values[s + pw]);
    float corners = propagateCornerSum(values[s - pw - 1u], values[s - pw + 1u],
                                       values[s + pw - 1u], values[s + pw + 1u]);
    float inv = inverseWeight[p];
    float value =
        propagateUpdate(values[s], edges, corners, inv, rhs[p], inv > 0.0 ? damping : 0.0);
    moved = moved || value != values[s];
    values[dst + p] = value;
  }
  workgroupSync();
  return moved;
}

// The coarsest level solved by plain sweeps to a fixed point (no pixel changes) or `cap` sweeps,
// ping-ponging between copies `home` and `other`; the result ends in `home`. Returns the sweeps
// run.
uint solveCoarsest(uvec4 lv, uint home, uint other, float damping, uint cap) {
  const uint w = lv.x, n = lv.x * lv.y;
  uint src = home, dst = other;
  uint sweeps = 0u;
  for (uint sweep = 0u; sweep < cap; ++sweep) {
    barrier(); // everyone has read `changed`
    if (gl_LocalInvocationID.x == 0u)
      changed = 0u;
    barrier();
    if (sweepLevel(lv, src, dst, damping))
      changed = 1u;
    workgroupSync();
    ++sweeps;
    uint t = src;
    src = dst;
    dst = t;
    if (changed == 0u)
      break;
  }
  if (src != home) { // the result is in the other copy: copy it back
    for (uint q = gl_LocalInvocationID.x; q < n; q += gl_WorkGroupSize.x) {
      uint p = padded(lv, int(q % w), int(q / w));
      values[home + p] = values[src + p];
    }
    workgroupSync();
  }
  return sweeps;
}

#endif
