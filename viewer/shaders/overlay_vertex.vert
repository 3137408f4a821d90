// Overlay vertex stage (strokes, segments, breakpoints, status text): reads vertex
// gl_VertexIndex (position, colour) from storage. Bindings: 0 = vertices (2 vec4 each).
// Draw rule: vkCmdDrawIndexed(indexCount) with uint32 indices, triangle list, no depth test.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "viewer_shared.h"

layout(std430, set = 0, binding = 0) readonly buffer Vertices {
  vec4 vertices[];
};

layout(location = 0) out vec4 colour;

void main() {
  uint v = uint(gl_VertexIndex); // the index buffer's value in an indexed draw
  colour = vertices[2 * v + 1];
  gl_Position = pc.viewProj * vec4(vertices[2 * v].xyz, 1.0);
}
