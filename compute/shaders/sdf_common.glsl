// Helpers shared by the sdf_*.comp shaders: node positions, slab addressing (sdf_shared.h) and the
// packed crossing-delta fields. Include after the push block (sdf_shared.h declares `pc`).
#ifndef GS_SDF_COMMON_GLSL
#define GS_SDF_COMMON_GLSL

vec3 sdfNodePosition(uvec3 node) { return pc.originVoxel.xyz + pc.originVoxel.w * vec3(node); }

// Slab holding z-layer k, and the node's index inside that slab.
uint sdfSlab(uint k) { return k / pc.dims.w; }
uint sdfLocalIndex(uvec3 node, uint slab) {
  return node.x + pc.dims.x * (node.y + pc.dims.y * (node.z - slab * pc.dims.w));
}

// Field `axis` (0, 1, 2) of packed = f0 + f1 * 2^10 + f2 * 2^20 with every |f| < 512: peel the
// lower fields off with sign extension. Exact for any order of the atomic adds that built it,
// because integer addition is associative.
int sdfUnpackField(int packed, uint axis) {
  int rest = packed;
  for (uint a = 0u; a < axis; ++a) {
    int f = bitfieldExtract(rest, 0, int(kSdfFieldBits));
    rest = (rest - f) >> int(kSdfFieldBits);
  }
  return axis == 2u ? rest : bitfieldExtract(rest, 0, int(kSdfFieldBits));
}
int sdfFieldUnit(uint axis) { return 1 << (int(kSdfFieldBits) * int(axis)); }

// Triangle id and stamp from the low word of a packed state (sdf_shared.h): uint(state).
uint sdfStateId(uint low) { return low & kSdfIdMask; }
uint sdfStateStamp(uint low) { return low >> kSdfStampShift; }

// Squared distance from p to a prepared triangle (engine/prepared_triangle.h: rows t0..t4), the
// same branch-free operations as the CPU reference's triangleDistanceSquared (engine/sdf.cpp).
// Branch-free matters on lavapipe, which runs every side of a divergent branch.
float sdfPreparedDistanceSquared(vec3 p, vec4 t0, vec4 t1, vec4 t2, vec4 t3, vec4 t4) {
  vec3 ap = p - t0.xyz;
  float s = dot(ap, t3.xyz) + t3.w;
  float w = dot(ap, t4.xyz);
  bool inside = s >= 0.0 && w >= 0.0 && s + w <= 1.0;
  vec3 q = ap - s * t1.xyz - w * t2.xyz;
  float plane = dot(q, q);
  float f = clamp(dot(ap, t1.xyz) * t0.w, 0.0, 1.0);
  vec3 e = ap - f * t1.xyz;
  float edge = dot(e, e);
  f = clamp(dot(ap, t2.xyz) * t1.w, 0.0, 1.0);
  e = ap - f * t2.xyz;
  edge = min(edge, dot(e, e));
  vec3 bp = ap - t1.xyz, bc = t2.xyz - t1.xyz;
  f = clamp(dot(bp, bc) * t2.w, 0.0, 1.0);
  e = bp - f * bc;
  edge = min(edge, dot(e, e));
  return inside ? min(plane, edge) : edge;
}

// The same for triangle `id` of a texel buffer of prepared triangles (5 texels each). Shaders
// that use it declare `textureBuffer prepared` and GL_EXT_samplerless_texture_functions.
#define SDF_PREPARED_DISTANCE_SQUARED(prepared, p, id)                                             \
  sdfPreparedDistanceSquared(                                                                      \
      (p), texelFetch(prepared, int(5u * (id))), texelFetch(prepared, int(5u * (id) + 1u)),        \
      texelFetch(prepared, int(5u * (id) + 2u)), texelFetch(prepared, int(5u * (id) + 3u)),        \
      texelFetch(prepared, int(5u * (id) + 4u)))

#endif

// Whether an offered squared distance (its float bits) replaces the held one: sdfCloser
// (gs_shared.h: closer by more than float rounding), and always over an empty state, whose
// kSdfEmptyBits read as a NaN.
bool sdfCloserBits(uint offeredBits, uint heldBits) {
  return heldBits == kSdfEmptyBits ||
         sdfCloser(uintBitsToFloat(offeredBits), uintBitsToFloat(heldBits));
}
