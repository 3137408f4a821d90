// Helpers of the propagate*.comp shaders (layout in propagate_shared.h).
#ifndef GS_PROPAGATE_COMMON_GLSL
#define GS_PROPAGATE_COMMON_GLSL

const uint kOutside = 0u, kFixed = 1u, kFree = 2u, kFrozen = 3u;

uint padded(uvec4 level, int i, int j) { return level.w + uint(i + 1) + level.z * uint(j + 1); }

// The restriction's residual at a Free pixel from its neighbours' differences to it (each 0 for a
// neighbour outside the domain; south is row j - 1), summed in the loop order over dy, dx that
// propagate_restrict.comp and propagate_tail.comp share (gs_shared.h propagateResidual).
float differenceResidual(float southWest, float south, float southEast, float west, float east,
                         float northWest, float north, float northEast, float inverseWeight,
                         float rhs) {
  float edges = 0.0, corners = 0.0;
  corners += southWest;
  edges += south;
  corners += southEast;
  edges += west;
  edges += east;
  corners += northWest;
  edges += north;
  corners += northEast;
  return propagateResidual(edges, corners, inverseWeight, rhs);
}

// The bilinear (9:3:3:1) prolongation at a fine pixel from the coarse cells (its own, the one
// toward it along x, along y, diagonally): `value` 0 and `inDomain` 0 for cells outside the
// domain, which are left out (the fine pixel's own cell never is).
float prolongBilinear(vec4 value, vec4 inDomain) {
  float sum = 0.0, weight = 0.0;
  sum += 9.0 * value.x;
  weight += 9.0 * inDomain.x;
  sum += 3.0 * value.y;
  weight += 3.0 * inDomain.y;
  sum += 3.0 * value.z;
  weight += 3.0 * inDomain.z;
  sum += 1.0 * value.w;
  weight += 1.0 * inDomain.w;
  return sum / weight;
}

#endif
