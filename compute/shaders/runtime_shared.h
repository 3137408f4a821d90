// Push-constant blocks of the runtime's own shaders, shared by GLSL and C++ (32-bit scalars and
// vec4 only; the C++ side pins sizes and offsets with static_assert in builtin_programs.h).
#ifndef GS_RUNTIME_SHARED_H
#define GS_RUNTIME_SHARED_H

#include "shared_begin.h"

// fill_sequence.comp: values[i] = scale * i + offset for i < count.
GS_PUSH_BLOCK(FillSequencePush) {
  uint count;
  uint scale;
  uint offset;
  uint pad;
}
GS_PUSH_END(FillSequencePush);

#include "shared_end.h"
#endif // GS_RUNTIME_SHARED_H
