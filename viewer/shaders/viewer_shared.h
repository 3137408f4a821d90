// The push-constant block of the viewer's draw pipelines (viewer/renderer.cpp, shaders/*.vert and
// *.frag), shared by GLSL and C++: 32-bit scalars and vec4 only. The C++ side pins the layout with
// static_assert in renderer.cpp.
//
// Vertices are pulled from a storage buffer, not vertex attributes: binding 0 holds two vec4 per
// vertex (mesh: position.xyz and normal.xyz; overlay: position.xyz and linear RGBA colour),
// indexed by gl_VertexIndex of an indexed draw (uint32 index buffer), so that the post-transform
// cache reuses shared vertices.
#ifndef GS_VIEWER_SHARED_H
#define GS_VIEWER_SHARED_H

#include "shared_begin.h"

GS_PUSH_BLOCK(DrawPush) {
  mat4 viewProj; // world (metres, Y up) to Vulkan clip space (y down, depth 0..1)
  vec4 colour;   // linear RGBA of a mesh; ignored by the overlay
  vec4 eye;      // xyz = camera position, w = 1; or xyz = direction toward the camera, w = 0
}
GS_PUSH_END(DrawPush);

#include "shared_end.h"
#endif // GS_VIEWER_SHARED_H
