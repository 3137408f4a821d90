// Opens a block of definitions shared by GLSL and C++ (push-constant structs and constants; 32-bit
// scalars and vec4 only). Include at the top of each *_shared.h, after its include guard, and
// close with shared_end.h. No include guard of its own: every shared header opens and closes it.
//   GS_CONST(type, name, value)  a constant (constexpr in C++)
//   GS_PUSH_BLOCK(Name) { ... } GS_PUSH_END(Name);  a push-constant block (a plain struct in C++,
//                                 which pins its layout with static_assert)
#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace gs::gpu {
using glm::mat4;
using glm::uvec4;
using glm::vec4;
using uint = uint32_t;
#define GS_CONST(type, name, value) constexpr type name = value
#define GS_PUSH_BLOCK(Name) struct Name
#define GS_PUSH_END(Name)
#ifndef GS_INLINE
#define GS_INLINE inline
#endif
#else
#define GS_CONST(type, name, value) const type name = value
#define GS_PUSH_BLOCK(Name) layout(push_constant) uniform Name
#define GS_PUSH_END(Name) pc
#ifndef GS_INLINE
#define GS_INLINE
#endif
#endif
