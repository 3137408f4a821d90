// Tension (Turquin et al. 2004, figure 7) on the GPU, the rules of engine/tension.cpp stage by
// stage: erosion and Bezier bridges per row, the window set-up around the bridges and the merge of
// its re-propagated d and re-solved z, and the distance-weighted z smoothing with its undo test.
// Bindings: 0 = field slabs[], 1 = classes, 2 = body mask (texels), 3 = d, 4 = z, 5 = bridged,
// 6 = scratch (uint per panel pixel), 7 = counters, 8 = window classes, 9 = window d, 10 = window
// unknown d, 11 = re-solved window z, 12 = ping, 13 = pong, 14 = inverse weight, 15 = move
// weight; 16, 17
// and 18 = ping, inverse weight and move weight again as R32F texel buffers, which the smoothing
// sweep reads (lavapipe gathers a texel fetch, loads a storage buffer lane by lane), 19 = pong as
// an R32F storage texel buffer, which it writes (an image store is one scatter); 2 = body mask,
// 20 = classes and 21 = d as texel buffers (R32UI, R32UI, R32F), which the per-row pass reads.
// Dispatch (specialization constant 0 = mode, tension_shared.h): kTensionBridge one thread per
// row; kTensionBridgedDistance (bridged pixels' box width, height); window modes (window width,
// height); kTensionUndo (box width, height), kTensionSmooth (box width, height) /
// kTensionSmoothBlock rounded up, kTensionSetup (box width + 2, height + 2) for the ring around
// the box, kTensionRowNear (box width, bridged rows).
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "gs_shared.h"
#include "tension_shared.h"

layout(constant_id = 0) const uint kMode = 0u;
// 1 when the field is one slab: fieldAt needs no switch over the slabs, which lavapipe runs case by
// case under lane masks (as marching_cubes.comp's kOneSlab).
layout(constant_id = 1) const uint kOneSlab = 0u;
layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Field {
  float v[];
}
field[kTensionMaxSlabs];
layout(std430, binding = 1) readonly buffer Classes {
  uint cls[];
};
layout(binding = 2) uniform utextureBuffer maskTexels;
layout(std430, binding = 3) buffer Distance {
  float dist[];
};
layout(std430, binding = 4) buffer Depth {
  float depth[];
};
layout(std430, binding = 5) buffer Bridged {
  uint bridged[];
};
layout(std430, binding = 6) buffer Scratch {
  uint scratch[];
};
layout(std430, binding = 7) buffer Counters {
  uint counters[];
};
layout(std430, binding = 8) buffer WindowClasses {
  uint windowCls[];
};
layout(std430, binding = 9) buffer WindowDistance {
  float windowDist[];
};
layout(std430, binding = 10) buffer Unknown {
  float unknown[];
};
layout(std430, binding = 11) readonly buffer Solved {
  float solved[];
};
layout(std430, binding = 12) buffer Ping {
  float ping[];
};
layout(std430, binding = 13) buffer Pong {
  float pong[];
};
layout(std430, binding = 14) buffer InverseWeight {
  float inverseWeight[];
};
layout(std430, binding = 15) buffer MoveWeight {
  float moveWeight[];
};
layout(binding = 16) uniform textureBuffer pingTexels;
layout(binding = 17) uniform textureBuffer inverseWeightTexels;
layout(binding = 18) uniform textureBuffer moveWeightTexels;
layout(binding = 19, r32f) uniform writeonly imageBuffer pongTexels;
layout(binding = 20) uniform utextureBuffer clsTexels;
layout(binding = 21) uniform textureBuffer distTexels;

const uint kOutside = 0u, kFixed = 1u, kFree = 2u;

// The smoothing's source at pixel (i, j) of a width x height image, 0 off the image.
float pingAt(int i, int j, int width, int height) {
  const bool inside = i >= 0 && j >= 0 && i < width && j < height;
  const float v = texelFetch(pingTexels, inside ? i + width * j : 0).x;
  return inside ? v : 0.0;
}

bool finite(float x) {
  return !isnan(x) && !isinf(x);
}

float fieldAt(ivec3 q) {
  if (kOneSlab != 0u)
    return field[0].v[uint(q.x) + pc.fieldDims.x * (uint(q.y) + pc.fieldDims.y * uint(q.z))];
  uint lps = pc.fieldDims.w;
  uint slab = uint(q.z) / lps;
  uint local = uint(q.x) + pc.fieldDims.x * (uint(q.y) + pc.fieldDims.y * (uint(q.z) - slab * lps));
  switch (slab) {
#define GS_SLAB(s)                                                                                 \
  case s:                                                                                          \
    return field[s].v[local];
    GS_SLAB(0) GS_SLAB(1) GS_SLAB(2) GS_SLAB(3) GS_SLAB(4) GS_SLAB(5) GS_SLAB(6) GS_SLAB(7)
#undef GS_SLAB
  }
  return 0.0;
}

// ScalarField::sample (engine/grid.cpp): the trilinear field at p, clamped to the grid.
float sampleField(vec3 p) {
  ivec3 dims = ivec3(pc.fieldDims.xyz);
  ivec3 c;
  vec3 t;
  trilinearSetup(p, pc.fieldOriginVoxel.xyz, pc.fieldOriginVoxel.w, dims, c, t);
  ivec3 top = dims - ivec3(1);
  return trilinearBlend(
      fieldAt(min(c + ivec3(0, 0, 0), top)), fieldAt(min(c + ivec3(1, 0, 0), top)),
      fieldAt(min(c + ivec3(0, 1, 0), top)), fieldAt(min(c + ivec3(1, 1, 0), top)),
      fieldAt(min(c + ivec3(0, 0, 1), top)), fieldAt(min(c + ivec3(1, 0, 1), top)),
      fieldAt(min(c + ivec3(0, 1, 1), top)), fieldAt(min(c + ivec3(1, 1, 1), top)), t);
}

vec2 centre(int i, int j) {
  return pc.grid.xy + pc.grid.z * vec2(i, j);
}

// Steps 1 and 2 of engine/tension.cpp for row j, sequentially as there (a bridge reads the
// slope at its left end from z already bridged in this row). Written as flat loops over the row
// (a pixel per iteration, the run bounds carried along) rather than loops over runs: the lanes
// are rows, whose runs differ, and nested loops that diverge run one lane's work at a time.
void bridgeRow(int j) {
  const int width = int(pc.image.x);
  const uint row = uint(j) * pc.image.x;
  const float pixel = pc.grid.z, erosion = pc.grid.w;
  // Erosion: a body-mask pixel is kept where its distance to the ends of its run of mask pixels,
  // min(k - s, e - k) + 0.5 pixels, exceeds erosion * d. Left to right: k - s into scratch.
  int s = 0;
  for (int k = 0; k < width; ++k) {
    if (texelFetch(maskTexels, int(row + uint(k))).x == 0u)
      s = k + 1;
    scratch[row + uint(k)] = uint(k - s); // past the run's end (s = k + 1): never read
  }
  // Right to left: the decision.
  int e = width - 1;
  for (int k = width - 1; k >= 0; --k) {
    uint kept = 0u;
    if (texelFetch(maskTexels, int(row + uint(k))).x == 0u) {
      e = k - 1;
    } else {
      float reach = (float(min(int(scratch[row + uint(k)]), e - k)) + 0.5) * pixel;
      float d = texelFetch(distTexels, int(row + uint(k))).x;
      if (!(texelFetch(clsTexels, int(row + uint(k))).x != kOutside && finite(d)))
        d = 0.0;
      kept = reach > erosion * d ? 1u : 0u;
    }
    scratch[row + uint(k)] = kept;
  }
  // Bridges: in each run [s, e] of pixels inside the outline, between consecutive kept pixels a
  // and b at least two apart.
  uint bridges = 0u, pixels = 0u;
  int lo = width, hi = -1;
  s = 0;
  int last = -1;
  for (int b = 0; b < width; ++b) {
    if (texelFetch(clsTexels, int(row + uint(b))).x == kOutside) {
      s = b + 1;
      last = -1;
      continue;
    }
    if (scratch[row + uint(b)] == 0u)
      continue;
    if (last >= 0 && b - last >= 2) {
      const int a = last;
      const bool bInside = b + 1 < width && texelFetch(clsTexels, int(row + uint(b + 1))).x != kOutside; // b < e
      const float za = depth[row + uint(a)], zb = depth[row + uint(b)];
      const float len = float(b - a) * pixel;
      const float chord = (zb - za) / len;
      float sa = a > s ? (za - depth[row + uint(a - 1)]) / pixel : chord;
      float sb = bInside ? (depth[row + uint(b + 1)] - zb) / pixel : chord;
      if (!finite(sa))
        sa = chord;
      if (!finite(sb))
        sb = chord;
      const vec2 excess = tensionBridgeExcess(sa, sb, chord);
      ++bridges;
      for (int m = a + 1; m < b; ++m) {
        uint idx = row + uint(m);
        if (texelFetch(clsTexels, int(idx)).x != kFree)
          continue;
        float t = float(m - a) / float(b - a);
        float z = tensionBridgeZ(za, chord, len, excess, t);
        float before = depth[idx];
        z = finite(before) ? (z < before ? before : z) : z;
        depth[idx] = z;
        bridged[idx] = 1u;
        ++pixels;
        lo = min(lo, m);
        hi = max(hi, m);
      }
    }
    last = b;
  }
  if (bridges > 0u)
    atomicAdd(counters[0], bridges);
  if (pixels > 0u) {
    atomicAdd(counters[1], pixels);
    atomicMin(counters[2], uint(lo));
    atomicMax(counters[3], uint(hi));
    atomicMin(counters[4], uint(j));
    atomicMax(counters[5], uint(j));
  }
}

void main() {
  if (kMode == kTensionBridge) {
    uint j = gl_GlobalInvocationID.x;
    if (gl_GlobalInvocationID.y > 0u || gl_GlobalInvocationID.x >= pc.image.y)
      return;
    bridgeRow(int(j));
    return;
  }
  const uvec2 id = gl_GlobalInvocationID.xy;
  const uint width = pc.image.x;
  if (kMode == kTensionBridgedDistance) {
    // Step 3's first loop: a bridged pixel's d from its new z (in the bridged pixels' box).
    if (id.x >= pc.window.z || id.y >= pc.window.w)
      return;
    const uvec2 q = id + pc.window.xy;
    const uint idx = q.x + width * q.y;
    if (bridged[idx] != 0u)
      dist[idx] = max(0.0, sampleField(vec3(centre(int(q.x), int(q.y)), depth[idx])));
    return;
  }
  if (kMode == kTensionWindow || kMode == kTensionUnknown || kMode == kTensionMerge) {
    if (id.x >= pc.window.z || id.y >= pc.window.w)
      return;
    const uint to = id.x + pc.window.z * id.y;
    const uint from = (pc.window.x + id.x) + width * (pc.window.y + id.y);
    if (kMode == kTensionWindow) {
      uint c = cls[from];
      uint flags = pc.bridgedRows.z;
      bool edge = (id.x == 0u && (flags & 1u) != 0u) || (id.y == 0u && (flags & 2u) != 0u) ||
                  (id.x == pc.window.z - 1u && (flags & 4u) != 0u) ||
                  (id.y == pc.window.w - 1u && (flags & 8u) != 0u);
      if (c == kFree && (bridged[from] != 0u || edge))
        c = kFixed;
      windowCls[to] = c;
      windowDist[to] = dist[from];
    } else if (kMode == kTensionUnknown) {
      // Only pixels whose d moved by more than the depth solver's tolerance are re-solved.
      bool moved = windowCls[to] == kFree && abs(windowDist[to] - dist[from]) > pc.params.x;
      unknown[to] = moved ? windowDist[to] : uintBitsToFloat(0x7FC00000u);
    } else {
      if (windowCls[to] != kFree)
        return;
      dist[from] = windowDist[to];
      if (finite(unknown[to]))
        depth[from] = solved[to];
    }
    return;
  }

  // Smoothing: pc.window is the box (first pixel, size), clipped to the image.
  const int reach = int(pc.image.z);
  if (kMode == kTensionRowNear) {
    const uint rows = pc.bridgedRows.y - pc.bridgedRows.x + 1u;
    if (id.x >= pc.window.z || id.y >= rows)
      return;
    const int i = int(pc.window.x + id.x);
    const uint row = (pc.bridgedRows.x + id.y) * width;
    const int c0 = max(int(pc.window.x), i - reach);
    const int c1 = min(int(pc.window.x + pc.window.z) - 1, i + reach);
    uint isNear = 0u;
    for (int c = c0; c <= c1 && isNear == 0u; ++c)
      isNear = bridged[row + uint(c)];
    scratch[row + uint(i)] = isNear;
    return;
  }
  const int height = int(pc.image.y);
  if (kMode == kTensionSetup) {
    if (id.x >= pc.window.z + 2u || id.y >= pc.window.w + 2u)
      return;
    const int i = int(pc.window.x + id.x) - 1, j = int(pc.window.y + id.y) - 1;
    if (i < 0 || j < 0 || i >= int(width) || j >= height)
      return;
    const uint idx = uint(i) + width * uint(j);
    const float value = cls[idx] != kOutside ? depth[idx] : 0.0;
    ping[idx] = value;
    pong[idx] = value;
    const bool inBox = id.x >= 1u && id.y >= 1u && id.x <= pc.window.z && id.y <= pc.window.w;
    if (!inBox)
      return;
    inverseWeight[idx] = 0.0;
    if (cls[idx] != kFree)
      return;
    const int r0 = max(int(pc.bridgedRows.x), j - reach);
    const int r1 = min(int(pc.bridgedRows.y), j + reach);
    uint isNear = 0u;
    for (int r = r0; r <= r1 && isNear == 0u; ++r)
      isNear = scratch[uint(i) + width * uint(r)];
    if (isNear == 0u)
      return;
      // In the garment: inside the image and not Outside (all 8 neighbours of a box pixel lie in
      // the box or its ring).
#define GS_IN(di, dj)                                                                              \
  ((i + (di) >= 0 && j + (dj) >= 0 && i + (di) < int(width) && j + (dj) < height &&                \
    cls[uint(i + (di)) + width * uint(j + (dj))] != kOutside)                                      \
       ? 1.0                                                                                       \
       : 0.0)
    float edges = scanOrderEdgeSum(GS_IN(0, -1), GS_IN(-1, 0), GS_IN(1, 0), GS_IN(0, 1));
    float corners = scanOrderCornerSum(GS_IN(-1, -1), GS_IN(1, -1), GS_IN(-1, 1), GS_IN(1, 1));
#undef GS_IN
    float inv = propagateInverseWeight(edges, corners);
    if (!(inv > 0.0))
      return;
    inverseWeight[idx] = inv;
    moveWeight[idx] = clamp(dist[idx] * pc.params.y, 0.0, 1.0);
    return;
  }
  if (id.x >= pc.window.z || id.y >= pc.window.w)
    return;
  const int i = int(pc.window.x + id.x), j = int(pc.window.y + id.y);
  const uint idx = uint(i) + width * uint(j);
  if (kMode == kTensionSmooth) {
    // pc.image.w sweeps (1 or 2) of the block of kTensionSmoothBlock^2 box pixels at id * block:
    // the first on the block grown by one pixel (its ring is the neighbouring blocks' first sweep,
    // recomputed bit for bit; past the box, the box's ring and beyond, pixels keep their value as
    // the box's ring does), the second on the block; only that is stored. Neighbours off the image
    // read 0 (the CPU's zero padding); the sums in the CPU's order. On lavapipe the loads and
    // stores are the sweep's cost: two sweeps cost one pass of them.
    const int kBlock = int(kTensionSmoothBlock);
    const int bx = int(pc.window.x) + kBlock * int(gl_GlobalInvocationID.x);
    const int by = int(pc.window.y) + kBlock * int(gl_GlobalInvocationID.y);
    const int boxX1 = int(pc.window.x + pc.window.z), boxY1 = int(pc.window.y + pc.window.w);
    if (bx >= boxX1 || by >= boxY1)
      return;
    // v (c, r) is pixel (bx - 2 + c, by - 2 + r); m (c, r) pixel (bx - 1 + c, by - 1 + r).
    float v[kTensionSmoothBlock + 4][kTensionSmoothBlock + 4];
    [[unroll]] for (int r = 0; r < kBlock + 4; ++r)
      [[unroll]] for (int c = 0; c < kBlock + 4; ++c)
        v[r][c] = pingAt(bx - 2 + c, by - 2 + r, int(width), height);
    float m[kTensionSmoothBlock + 2][kTensionSmoothBlock + 2];
    float inv[kTensionSmoothBlock + 2][kTensionSmoothBlock + 2];
    float move[kTensionSmoothBlock + 2][kTensionSmoothBlock + 2];
    [[unroll]] for (int r = 0; r < kBlock + 2; ++r)
      [[unroll]] for (int c = 0; c < kBlock + 2; ++c) {
        const int i = bx - 1 + c, j = by - 1 + r;
        const bool inBox = i >= int(pc.window.x) && j >= int(pc.window.y) && i < boxX1 && j < boxY1;
        const int at = inBox ? i + int(width) * j : 0;
        inv[r][c] = inBox ? texelFetch(inverseWeightTexels, at).x : 0.0;
        move[r][c] = texelFetch(moveWeightTexels, at).x;
        const float edgeSum =
            scanOrderEdgeSum(v[r][c + 1], v[r + 1][c], v[r + 1][c + 2], v[r + 2][c + 1]);
        const float cornerSum =
            scanOrderCornerSum(v[r][c], v[r][c + 2], v[r + 2][c], v[r + 2][c + 2]);
        m[r][c] = inv[r][c] > 0.0
                      ? propagateUpdate(v[r + 1][c + 1], edgeSum, cornerSum, inv[r][c], 0.0,
                                        move[r][c])
                      : v[r + 1][c + 1];
      }
    const bool twoSweeps = pc.image.w == 2u;
    [[unroll]] for (int r = 0; r < kBlock; ++r)
      [[unroll]] for (int c = 0; c < kBlock; ++c) {
        const int i = bx + c, j = by + r;
        if (i >= boxX1 || j >= boxY1)
          continue;
        float value = m[r + 1][c + 1];
        if (twoSweeps && inv[r + 1][c + 1] > 0.0) {
          const float edgeSum =
              scanOrderEdgeSum(m[r][c + 1], m[r + 1][c], m[r + 1][c + 2], m[r + 2][c + 1]);
          const float cornerSum =
              scanOrderCornerSum(m[r][c], m[r][c + 2], m[r + 2][c], m[r + 2][c + 2]);
          value = propagateUpdate(m[r + 1][c + 1], edgeSum, cornerSum, inv[r + 1][c + 1], 0.0,
                                  move[r + 1][c + 1]);
        }
        imageStore(pongTexels, i + int(width) * j, vec4(value));
      }
    return;
  }
  if (kMode == kTensionUndo) {
    // ping holds the last sweep's result here (the host binds it so).
    const float smoothed = ping[idx];
    if (cls[idx] != kFree || smoothed == depth[idx])
      return;
    if (sampleField(vec3(centre(i, j), smoothed)) < 0.0) {
      atomicAdd(counters[6], 1u);
      return;
    }
    depth[idx] = smoothed;
  }
}
