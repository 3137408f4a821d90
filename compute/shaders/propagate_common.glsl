// Helpers of the propagate*.comp shaders (layout in propagate_shared.h).
#ifndef GS_PROPAGATE_COMMON_GLSL
#define GS_PROPAGATE_COMMON_GLSL

const uint kOutside = 0u, kFixed = 1u, kFree = 2u, kFrozen = 3u;

uint padded(uvec4 level, int i, int j) { return level.w + uint(i + 1) + level.z * uint(j + 1); }

#endif
