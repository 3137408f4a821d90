// Garment depth per pixel: the layer walk of engine/solve_depth.cpp down the view ray.
// Bindings: 0 = field slabs[], 1 = distance d (NaN = skip), 2 = view info, 3 = z, 4 = counts,
// 5 = the field as R32F texels (the one-slab variant reads these, the other slabs[]).
// Dispatch: one thread per pixel, threads (width, height); layouts in solve_depth_shared.h.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "solve_depth_shared.h"

// 1 when the field is one slab, read from binding 5: layerCorners needs no switch over the slabs,
// which lavapipe runs case by case under lane masks (as marching_cubes.comp's kOneSlab), and its
// texel fetches are gathers where storage-buffer loads run lane by lane.
layout(constant_id = 0) const uint kOneSlab = 0u;
layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 0) readonly buffer Field { float v[]; } field[kSolveDepthMaxSlabs];
layout(std430, binding = 1) readonly buffer Distance { float distance[]; };
layout(std430, binding = 2) readonly buffer Info { uint info[]; };
layout(std430, binding = 3) writeonly buffer Depth { float depth[]; };
layout(std430, binding = 4) buffer Counts { uint counts[]; };
layout(binding = 5) uniform textureBuffer fieldTexels;

// The ray of this invocation: trilinear set-up of its x and y (gs_shared.h), done once.
vec2 rayT;
uint rayColumn[4]; // local index of the (x, y) corners 00, 10, 01, 11 in layer 0
float rayD;

// The four (x, y) corners of z-layer k. Each branch indexes the slab array with a constant, so
// no non-uniform descriptor indexing is needed.
vec4 layerCorners(uint k) {
  uint slab = k / pc.fieldDims.w;
  uint base = (k - slab * pc.fieldDims.w) * pc.fieldDims.x * pc.fieldDims.y;
  uvec4 i = uvec4(rayColumn[0], rayColumn[1], rayColumn[2], rayColumn[3]) + base;
  if (kOneSlab != 0u)
    return vec4(texelFetch(fieldTexels, int(i.x)).x, texelFetch(fieldTexels, int(i.y)).x,
                texelFetch(fieldTexels, int(i.z)).x, texelFetch(fieldTexels, int(i.w)).x);
  switch (slab) {
#define GS_SLAB(s)                                                                                \
  case s:                                                                                         \
    return vec4(field[s].v[i.x], field[s].v[i.y], field[s].v[i.z], field[s].v[i.w]);
    GS_SLAB(0) GS_SLAB(1) GS_SLAB(2) GS_SLAB(3) GS_SLAB(4) GS_SLAB(5) GS_SLAB(6)
    GS_SLAB(7)
#undef GS_SLAB
  }
  return vec4(0.0);
}

// The field on the ray at node layer k: the four (x, y) corners blended in x then y, with the
// arithmetic of engine/solve_depth.cpp's Column::at (and so of trilinearBlend at a layer).
float columnAt(int k) {
  vec4 c = layerCorners(uint(k));
  return mix(mix(c.x, c.y, rayT.x), mix(c.z, c.w, rayT.x), rayT.y);
}

// The root, in layer units, of the linear function with a at layer k and b at k + 1 (a <= 0 < b).
float cellRoot(int k, float a, float b) { return float(k) + clamp(a / (a - b), 0.0, 1.0); }

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  if (id.x >= pc.image.x || id.y >= pc.image.y)
    return;
  uint pixel = id.x + pc.image.x * id.y;
  float d = distance[pixel];
  if (isnan(d)) {
    depth[pixel] = uintBitsToFloat(0x7FC00000u);
    return;
  }
  vec3 origin = pc.fieldOriginVoxel.xyz;
  float voxel = pc.fieldOriginVoxel.w;
  ivec3 dims = ivec3(pc.fieldDims.xyz);
  vec2 c = pc.view.xy + pc.view.z * vec2(id);
  ivec3 cell;
  vec3 t;
  trilinearSetup(vec3(c, origin.z), origin, voxel, dims, cell, t);
  rayT = t.xy;
  for (int corner = 0; corner < 4; ++corner) {
    ivec2 q = min(cell.xy + ivec2(corner & 1, corner >> 1), dims.xy - 1);
    rayColumn[corner] = uint(q.x) + uint(dims.x) * uint(q.y);
  }
  rayD = d;

  const float zTop = pc.params.z, zBottom = pc.params.w;
  float start = zTop;
  uint topBits = info[0];
  if (topBits != 0u) {
    float bodyTop =
        uintBitsToFloat((topBits & 0x80000000u) != 0u ? (topBits & 0x7FFFFFFFu) : ~topBits);
    start = min(zTop, bodyTop + max(d, 0.0) + 2.0 * voxel + pc.view.z);
  }
  start = max(start, zBottom);

  // The CPU's layer walk (engine/solve_depth.cpp solveRay), step for step: from the start rounded
  // up to a node layer, skip g / voxel layers while the field stays above d, then take the linear
  // root in the first cell that reaches d; the front-most closest layer when none does.
  const float invVoxel = 1.0 / voxel;
  const int top = int(clamp(ceil((start - zBottom) * invVoxel), 0.0, float(dims.z - 1)));
  int k = top;
  float gk = columnAt(k) - rayD;
  bool solved = false;
  float layer = float(k);
  if (gk <= 0.0) { // the d-surface reaches past the start: nothing nearer is known
    solved = gk == 0.0;
  } else {
    const float skipScale = 0.999 * invVoxel;
    for (uint step = 0u; step < pc.image.z && k > 0 && !solved; ++step) {
      int m = max(k - max(1, int(gk * skipScale)), 0);
      float gm = columnAt(m) - rayD;
      if (gm > 0.0) {
        k = m;
        gk = gm;
        continue;
      }
      float gUpper = m + 1 == k ? gk : columnAt(m + 1) - rayD;
      solved = true;
      if (gUpper > 0.0) {
        layer = cellRoot(m, gm, gUpper);
      } else { // the bound failed (a field that is not a distance): first layer at or below d
        layer = cellRoot(m, gm, gk);
        for (int l = k - 1; l > m; --l) {
          float gl = columnAt(l) - rayD;
          if (gl <= 0.0) {
            layer = cellRoot(l, gl, columnAt(l + 1) - rayD);
            break;
          }
        }
      }
    }
    if (!solved) { // linear between layers, so the closest approach is at a layer
      float best = 1.0 / 0.0;
      layer = float(top);
      for (int l = top; l >= 0; --l) {
        float gl = abs(columnAt(l) - rayD);
        if (gl < best) {
          best = gl;
          layer = float(l);
        }
      }
    }
  }
  float result = zBottom + voxel * layer;
  depth[pixel] = result;
  atomicAdd(counts[solved ? 0 : 1], 1u);
}
