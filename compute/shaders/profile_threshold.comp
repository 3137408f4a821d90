// The threshold field of one profile garment, F = measure - threshold per node, the GPU version
// of ProfileSolver::build's node loop (engine/profile.cpp, ProfileEvaluator: same cases, same
// order of operations), and the running envelope of the layers: min over the garments so far of
// (F_j - gap), and the ground of garments beneath the design when there is one (engine/layers.h:
// the envelope then starts as the ground), so that each garment's F is min(F, envelope), the
// CPU's min over inner layers and ground, bit for bit (min is exact).
// Bindings: 0 body distance slabs[], 1 prism, 2 params, 3 strokes, 4 points, 5 garment F slabs[],
// 6 envelope slabs[] (read when flags.z, written when strokesRight.z), 7 active bricks
// (profile_shared.h). Dispatch, one node a thread, nodes past the grid skipped: every-node mode
// the box's node counts (node = thread id + pc.box.xyz); bricks mode as profile_shared.h says.
//
// Cost on lavapipe: a branch runs both sides under a lane mask, but a loop stops once no lane is
// left in it, so the evaluation is a loop of zero or one trip: a group of eight lanes (eight
// nodes of one brick row in bricks mode) that are all far or deep skips it.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "profile_shared.h"

layout(constant_id = 0) const uint kMode = kProfileModeEveryNode;
// 1 when every field is one slab (slab 0): the reads and writes need no switch over the slabs,
// which lavapipe would run case by case under lane masks.
layout(constant_id = 1) const uint kOneSlab = 0u;
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Body {
  float v[];
}
body[kProfileMaxSlabs];
layout(std430, binding = 1) readonly buffer Prism {
  float prism[];
};
layout(std430, binding = 2) readonly buffer Params {
  vec4 params[];
};
layout(std430, binding = 3) readonly buffer Strokes {
  uvec2 strokes[];
};
layout(std430, binding = 4) readonly buffer Points {
  vec2 points[];
};
layout(std430, binding = 5) writeonly buffer Garment {
  float v[];
}
garment[kProfileMaxSlabs];
layout(std430, binding = 6) buffer Envelope {
  float v[];
}
envelope[kProfileMaxSlabs];
layout(std430, binding = 7) readonly buffer Bricks {
  uint bricks[];
};

const float kFar = kProfileFar; // clip value of a node no stroke of its region reaches

// The body axis's start and length, and its direction: loaded once per invocation in main()
// (a storage-buffer load runs lane by lane on lavapipe), for all of its nodes.
vec4 gBodyStart;
vec3 gBodyDir;
vec4 gArms[4]; // params[kProfileParamArms + i], likewise

float nanValue() {
  return uintBitsToFloat(0x7fc00000u);
}

// Each slab array is indexed with constants only, so no non-uniform descriptor indexing is needed.
#define GS_SLAB_CASES(X) X(0) X(1) X(2) X(3) X(4) X(5) X(6) X(7)
float readBody(uint slab, uint local) {
  if (kOneSlab != 0u)
    return body[0].v[local];
  switch (slab) {
#define GS_READ(s)                                                                                 \
  case s:                                                                                          \
    return body[s].v[local];
    GS_SLAB_CASES(GS_READ)
#undef GS_READ
  }
  return nanValue();
}
float readEnvelope(uint slab, uint local) {
  if (kOneSlab != 0u)
    return envelope[0].v[local];
  switch (slab) {
#define GS_READ(s)                                                                                 \
  case s:                                                                                          \
    return envelope[s].v[local];
    GS_SLAB_CASES(GS_READ)
#undef GS_READ
  }
  return nanValue();
}
void writeFields(uint slab, uint local, float f, float e) {
  if (kOneSlab != 0u) {
    garment[0].v[local] = f;
    envelope[0].v[local] = e;
    return;
  }
  switch (slab) {
#define GS_WRITE(s)                                                                                \
  case s:                                                                                          \
    garment[s].v[local] = f;                                                                       \
    envelope[s].v[local] = e;                                                                      \
    break;
    GS_SLAB_CASES(GS_WRITE)
#undef GS_WRITE
  }
}

void writeGarment(uint slab, uint local, float f) {
  if (kOneSlab != 0u) {
    garment[0].v[local] = f;
    return;
  }
  switch (slab) {
#define GS_WRITE(s)                                                                                \
  case s:                                                                                          \
    garment[s].v[local] = f;                                                                       \
    break;
    GS_SLAB_CASES(GS_WRITE)
#undef GS_WRITE
  }
}

// The value of stroke s at t inside its range (linear interpolation between its points).
float strokeValue(uint s, float t) {
  uint first = strokes[s].x, count = strokes[s].y;
  uint it = 0u; // the first point with t < point.t (std::upper_bound)
  while (it < count && !(t < points[first + it].x))
    ++it;
  if (it == 0u)
    return points[first].y;
  if (it == count)
    return points[first + count - 1u].y;
  return profileStrokeLerp(points[first + it - 1u], points[first + it], t);
}

// The strokes [first, first + count) of one axis at parameter t (profile.cpp axisValue): the
// largest d of the strokes within the clip margin of t; has = false where none is.
float axisThreshold(uint first, uint count, float t, float len, bool joinedStart, out bool has) {
  float margin = pc.band.w;
  float threshold = 0.0;
  has = false;
  for (uint s = first; s < first + count; ++s) {
    float t0 = points[strokes[s].x].x, t1 = points[strokes[s].x + strokes[s].y - 1u].x;
    float clip = profileStrokeClip(t, t0, t1, len, joinedStart);
    if (clip <= margin) {
      float d = strokeValue(s, clamp(t, t0, t1));
      if (!has || !(d <= threshold))
        threshold = d;
      has = true;
    }
  }
  return threshold;
}

// ProfileEvaluator's threshold at p; has = false where no stroke covers p.
float threshold(vec3 p, out bool has) {
  vec4 bodyStart = gBodyStart;
  vec3 bodyDir = gBodyDir;
  float margin = pc.band.w, blend = pc.blend.x;
  float bAlong = dot(p - bodyStart.xyz, bodyDir);
  float rBody = length(p - bodyStart.xyz - bAlong * bodyDir);
  bool hasB;
  float b =
      axisThreshold(pc.strokes.x, pc.strokes.y, bAlong / bodyStart.w, bodyStart.w, false, hasB);
  // The arm side with the largest g (engine/profile.h).
  float g = -kFar;
  int arm = -1;
  float armAlong = 0.0;
  for (uint a = 0u; a < pc.flags.w; ++a) {
    vec4 start = a == 0u ? gArms[0] : gArms[2];
    vec3 dir = a == 0u ? gArms[1].xyz : gArms[3].xyz;
    float along = dot(p - start.xyz, dir);
    float ga = min(along, rBody - length(p - start.xyz - along * dir));
    if (ga > g) {
      g = ga;
      arm = int(a);
      armAlong = along;
    }
  }
  if (arm < 0 || g <= -blend - margin) {
    has = hasB;
    return b;
  }
  vec4 armStart = arm == 0 ? gArms[0] : gArms[2];
  uint side = uint(arm == 0 ? gArms[1].w : gArms[3].w);
  uvec2 armStrokes = side == 0u ? pc.strokes.zw : pc.strokesRight.xy;
  if (armStrokes.y == 0u) { // sleeveless on this side: the body's surface is cut at g = 0
    has = hasB && g < margin;
    return b;
  }
  bool hasA;
  float a =
      axisThreshold(armStrokes.x, armStrokes.y, armAlong / armStart.w, armStart.w, true, hasA);
  return profileBlend(hasB, b, hasA, a, g, blend, margin, has);
}

// Node (i, j, k): F, and the envelope when later layers need it.
void evaluateNode(uvec3 id, bool fill) {
  uint slab = id.z / pc.dims.w;
  uint local = id.x + pc.dims.x * (id.y + pc.dims.y * (id.z - slab * pc.dims.w));
  float d = readBody(slab, local);
  vec3 p = pc.originVoxel.xyz + pc.originVoxel.w * vec3(id);
  vec4 bodyStart = gBodyStart;
  float bodyT = dot(p - bodyStart.xyz, gBodyDir) / bodyStart.w;
  float depth = (pc.blend.w - bodyT) * bodyStart.w; // metres below the hips
  float lowest = d;
  for (uint trip = (pc.flags.y != 0u && depth > 0.0) ? 1u : 0u; trip > 0u; --trip)
    lowest = min(d, prism[id.x + pc.dims.x * id.z]);
  // Positive far out, where no surface can pass; the body distance deep inside; else evaluated.
  float f = lowest > pc.band.x ? lowest - pc.band.z : (d < pc.band.y ? d : nanValue());
  bool evaluate = !fill && !(lowest > pc.band.x) && !(d < pc.band.y);
  for (uint trip = evaluate ? 1u : 0u; trip > 0u; --trip) {
    bool has;
    float t = threshold(p, has);
    if (!has) {
      f = nanValue();
    } else {
      float measure = pc.flags.x != 0u ? profileSkirtMeasure(d, lowest, depth, pc.blend.y) : d;
      f = measure - t;
      if (pc.flags.z != 0u) {
        float e = readEnvelope(slab, local);
        if (!isnan(e))
          f = min(f, e);
      }
    }
  }
  if (pc.strokesRight.z == 0u || fill) {
    writeGarment(slab, local, f);
    return;
  }
  float e = f - pc.blend.z;
  if (pc.flags.z != 0u) {
    float old = readEnvelope(slab, local);
    e = isnan(old) ? e : (isnan(f) ? old : min(old, e));
  }
  writeFields(slab, local, f, e);
}

void main() {
  gBodyStart = params[kProfileParamBodyStart];
  gBodyDir = params[kProfileParamBodyDir].xyz;
  for (uint i = 0u; i < 4u; ++i)
    gArms[i] = params[kProfileParamArms + i];
  if (kMode == kProfileModeBricks) {
    // One invocation per (x, y) of a brick, its kProfileBrickNodes nodes along z in turn.
    uint brick = gl_GlobalInvocationID.y + kProfileBricksPerRow * gl_GlobalInvocationID.z;
    uint n = gl_GlobalInvocationID.x;
    if (brick >= pc.box.w || n >= kProfileBrickNodes * kProfileBrickNodes)
      return;
    uint packed = bricks[brick];
    bool fill = (packed & kProfileBrickEvaluate) == 0u; // a neighbour: the cheap values only
    packed &= ~kProfileBrickEvaluate;
    uvec3 first =
        kProfileBrickNodes * uvec3(packed & 1023u, (packed >> 10u) & 1023u, packed >> 20u) +
        uvec3(n % kProfileBrickNodes, n / kProfileBrickNodes, 0u);
    if (first.x >= pc.dims.x || first.y >= pc.dims.y)
      return;
    for (uint z = 0u; z < kProfileBrickNodes; ++z)
      if (first.z + z < pc.dims.z)
        evaluateNode(first + uvec3(0u, 0u, z), fill);
    return;
  }
  uvec3 id = gl_GlobalInvocationID + pc.box.xyz;
  if (id.x >= pc.dims.x || id.y >= pc.dims.y || id.z >= pc.dims.z)
    return;
  evaluateNode(id, false);
}
