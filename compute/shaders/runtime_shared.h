// Push-constant blocks of the runtime's own shaders, shared by GLSL and C++ (32-bit scalars and
// vec4 only; the C++ side pins sizes and offsets with static_assert in builtin_programs.h).
#ifndef GS_RUNTIME_SHARED_H
#define GS_RUNTIME_SHARED_H

#ifdef __cplusplus
#include <cstdint>
namespace gs::gpu {
#define GS_PUSH_BLOCK(Name) struct Name
#define GS_PUSH_END(Name)
using uint = uint32_t;
#else
#define GS_PUSH_BLOCK(Name) layout(push_constant) uniform Name
#define GS_PUSH_END(Name) pc
#endif

// fill_sequence.comp: values[i] = scale * i + offset for i < count.
GS_PUSH_BLOCK(FillSequencePush) {
  uint count;
  uint scale;
  uint offset;
  uint pad;
} GS_PUSH_END(FillSequencePush);

#ifdef __cplusplus
} // namespace gs::gpu
#undef GS_PUSH_BLOCK
#undef GS_PUSH_END
#endif
#endif // GS_RUNTIME_SHARED_H
