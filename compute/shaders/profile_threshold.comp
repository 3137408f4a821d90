// The threshold field of one profile garment, F = measure - threshold per node, the GPU version
// of ProfileSolver::build's node loop (engine/profile.cpp, ProfileEvaluator: same cases, same
// order of operations), and the running envelope of the layers (min over garments so far).
// Bindings: 0 body distance slabs[], 1 prism, 2 params, 3 strokes, 4 points, 5 garment F slabs[],
// 6 envelope slabs[] (read when flags.z, written when strokesRight.z) (profile_shared.h).
// Dispatch: the box's node counts (engine/profile.h's work bound; the whole grid unbounded) in
// threads, one node each, node = thread id + pc.box.xyz; nodes past the grid are skipped.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "profile_shared.h"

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

const float kFar = 1e6; // clip value of a node no stroke of its region reaches (profile.cpp)

float nanValue() {
  return uintBitsToFloat(0x7fc00000u);
}

// Each slab array is indexed with constants only, so no non-uniform descriptor indexing is needed.
#define GS_SLAB_CASES(X) X(0) X(1) X(2) X(3) X(4) X(5) X(6) X(7)
float readBody(uint slab, uint local) {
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
  switch (slab) {
#define GS_WRITE(s)                                                                                \
  case s:                                                                                          \
    garment[s].v[local] = f;                                                                       \
    break;
    GS_SLAB_CASES(GS_WRITE)
#undef GS_WRITE
  }
}

float smoothstepOf(float edge0, float edge1, float x) {
  float s = clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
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
  vec2 a = points[first + it - 1u], b = points[first + it];
  float f = (t - a.x) / (b.x - a.x);
  return a.y + f * (b.y - a.y);
}

// The strokes [first, first + count) of one axis at parameter t (profile.cpp axisValue): the
// largest d of the strokes within the clip margin of t; has = false where none is.
float axisThreshold(uint first, uint count, float t, float len, bool joinedStart, out bool has) {
  float margin = pc.band.w;
  float threshold = 0.0;
  has = false;
  for (uint s = first; s < first + count; ++s) {
    float t0 = points[strokes[s].x].x, t1 = points[strokes[s].x + strokes[s].y - 1u].x;
    float beyondEnd = (t - t1) * len;
    float beforeStart = (joinedStart && t0 <= 0.0) ? -kFar : (t0 - t) * len;
    float clip = max(beyondEnd, beforeStart);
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
  vec4 bodyStart = params[kProfileParamBodyStart];
  vec3 bodyDir = params[kProfileParamBodyDir].xyz;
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
    vec4 start = params[kProfileParamArms + 2u * a];
    vec3 dir = params[kProfileParamArms + 2u * a + 1u].xyz;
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
  vec4 armStart = params[kProfileParamArms + 2u * uint(arm)];
  uint side = uint(params[kProfileParamArms + 2u * uint(arm) + 1u].w);
  uvec2 armStrokes = side == 0u ? pc.strokes.zw : pc.strokesRight.xy;
  if (armStrokes.y == 0u) { // sleeveless on this side: the body's surface is cut at g = 0
    has = hasB && g < margin;
    return b;
  }
  bool hasA;
  float a =
      axisThreshold(armStrokes.x, armStrokes.y, armAlong / armStart.w, armStart.w, true, hasA);
  float w = smoothstepOf(-blend, blend, g);
  if (hasB && hasA) {
    has = true;
    return (1.0 - w) * b + w * a;
  }
  if (hasB) {
    has = g < margin;
    return b;
  }
  has = hasA && g > -margin;
  return a;
}

// Node (i, j, k): F, and the envelope when later layers need it.
void evaluateNode(uvec3 id) {
  uint slab = id.z / pc.dims.w;
  uint local = id.x + pc.dims.x * (id.y + pc.dims.y * (id.z - slab * pc.dims.w));
  float d = readBody(slab, local);
  vec3 p = pc.originVoxel.xyz + pc.originVoxel.w * vec3(id);
  vec4 bodyStart = params[kProfileParamBodyStart];
  float bodyT = dot(p - bodyStart.xyz, params[kProfileParamBodyDir].xyz) / bodyStart.w;
  float depth = (pc.blend.w - bodyT) * bodyStart.w; // metres below the hips
  float lowest = (pc.flags.y != 0u && depth > 0.0) ? min(d, prism[id.x + pc.dims.x * id.z]) : d;
  float f;
  if (lowest > pc.band.x) {
    f = lowest - pc.band.z; // positive: no surface can pass here
  } else if (d < pc.band.y) {
    f = d; // deep inside the body
  } else {
    bool has;
    float t = threshold(p, has);
    if (!has) {
      f = nanValue();
    } else {
      float measure = d;
      if (pc.flags.x != 0u && depth > 0.0) {
        float w = smoothstepOf(0.0, pc.blend.y, depth);
        measure = d + w * (lowest - d);
      }
      f = measure - t;
      if (pc.flags.z != 0u) {
        float e = readEnvelope(slab, local);
        if (!isnan(e))
          f = min(f, e - pc.blend.z);
      }
    }
  }
  if (pc.strokesRight.z == 0u) {
    writeGarment(slab, local, f);
    return;
  }
  float e = f;
  if (pc.flags.z != 0u) {
    float old = readEnvelope(slab, local);
    e = isnan(old) ? f : (isnan(f) ? old : min(old, f));
  }
  writeFields(slab, local, f, e);
}

void main() {
  uvec3 id = gl_GlobalInvocationID + pc.box.xyz;
  if (id.x >= pc.dims.x || id.y >= pc.dims.y || id.z >= pc.dims.z)
    return;
  evaluateNode(id);
}
