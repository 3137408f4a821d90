// Helpers of the body_view_*.comp shaders.
#ifndef GS_BODY_VIEW_COMMON_GLSL
#define GS_BODY_VIEW_COMMON_GLSL

// An unsigned order equal to the float order (finite floats): flip all bits of negatives, set
// the sign bit of positives. 0 is below every mapped float and 0xFFFFFFFF above.
uint bodyViewOrderedBits(float f) {
  uint u = floatBitsToUint(f);
  return (u & 0x80000000u) != 0u ? ~u : (u | 0x80000000u);
}
float bodyViewFromOrderedBits(uint o) {
  return uintBitsToFloat((o & 0x80000000u) != 0u ? (o & 0x7FFFFFFFu) : ~o);
}

#endif
