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


#endif
