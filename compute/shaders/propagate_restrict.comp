// Restriction: coarse rhs = 4 * mean residual (gs_shared.h) of the block's Free pixels, values 0.
// Bindings: 0 = values, 1 = cls, 2 = inverseWeight, 3 = rhs, 4 = stats (propagate_shared.h); 0 and
// 3 written as R32F storage texel buffers, 1 and 2 read as uniform texel buffers (R32UI, R32F),
// 5 = values and 6 = rhs read as R32F uniform texel buffers (on lavapipe a storage-buffer access
// at a per-lane address runs lane by lane, a texel fetch or image store is one gather or scatter).
// Dispatch: threads = the coarse level's (w, h). Each invocation loads the 4x4 fine window around
// its 2x2 block once (the four 3x3 stencils share it; on lavapipe the loads and the loop over
// neighbours were most of the time) and leaves out neighbours that are Outside by adding 0, so the
// sums are those of the loop over in-domain neighbours, term for term.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, r32f) uniform writeonly imageBuffer valuesOut;
layout(binding = 1) uniform utextureBuffer cls;
layout(binding = 2) uniform textureBuffer inverseWeight;
layout(binding = 3, r32f) uniform writeonly imageBuffer rhsOut;
layout(std430, binding = 4) readonly buffer Stats { uint stats[]; };
layout(binding = 5) uniform textureBuffer values;
layout(binding = 6) uniform textureBuffer rhs;

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  if (id.x >= pc.coarse.x || id.y >= pc.coarse.y || stats[kPropagateDone] != 0u)
    return;
  uint P = padded(pc.coarse, int(id.x), int(id.y));
  imageStore(valuesOut, int(pc.select.z + P - pc.coarse.w), vec4(0.0));
  float result = 0.0;
  if (texelFetch(cls, int(P)).x == kFree) {
    // Window pixel (a, b), a, b in 0..3, is fine pixel (2 id.x - 1 + a, 2 id.y - 1 + b), clamped
    // onto the padding ring past the level's top and right edges (Outside there, never read as a
    // value).
    const int w = int(pc.level.x), h = int(pc.level.y);
    uint at[4][4];
    uint c[4][4];
    float v[4][4];
    [[unroll]] for (int b = 0; b < 4; ++b)
      [[unroll]] for (int a = 0; a < 4; ++a) {
        int i = min(2 * int(id.x) - 1 + a, w), j = min(2 * int(id.y) - 1 + b, h);
        at[b][a] = padded(pc.level, i, j);
        c[b][a] = texelFetch(cls, int(at[b][a])).x;
        v[b][a] = texelFetch(values, int(pc.select.x + at[b][a] - pc.level.w)).x;
      }
    float sum = 0.0;
    int count = 0;
    [[unroll]] for (int dj = 0; dj < 2; ++dj)
      [[unroll]] for (int di = 0; di < 2; ++di) {
        const int a = 1 + di, b = 1 + dj;
        if (2 * int(id.x) + di >= w || 2 * int(id.y) + dj >= h || c[b][a] != kFree)
          continue;
        float centre = v[b][a];
        // The loop order of dy, dx in -1..1: edges (0,-1), (-1,0), (1,0), (0,1), corners
        // (-1,-1), (1,-1), (-1,1), (1,1).
#define GS_DIFF(dx, dy) (c[b + (dy)][a + (dx)] != kOutside ? v[b + (dy)][a + (dx)] - centre : 0.0)
        float edges = 0.0, corners = 0.0;
        corners += GS_DIFF(-1, -1);
        edges += GS_DIFF(0, -1);
        corners += GS_DIFF(1, -1);
        edges += GS_DIFF(-1, 0);
        edges += GS_DIFF(1, 0);
        corners += GS_DIFF(-1, 1);
        edges += GS_DIFF(0, 1);
        corners += GS_DIFF(1, 1);
#undef GS_DIFF
        uint p = at[b][a];
        sum += propagateResidual(edges, corners, texelFetch(inverseWeight, int(p)).x,
                                 texelFetch(rhs, int(p)).x);
        ++count;
      }
    result = count > 0 ? 4.0 * sum / float(count) : 0.0;
  }
  imageStore(rhsOut, int(P), vec4(result));
}
