// Overlay vertex stage (strokes, segments, breakpoints): pulls corner gl_VertexIndex's vertex
// (position, colour) through the index buffer. Bindings: 0 = vertices (2 vec4 each), 1 = indices.
// Draw rule: vkCmdDraw(indexCount), triangle list, no depth test.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "viewer_shared.h"

layout(std430, set = 0, binding = 0) readonly buffer Vertices {
  vec4 vertices[];
};
layout(std430, set = 0, binding = 1) readonly buffer Indices {
  uint indices[];
};

layout(location = 0) out vec4 colour;

void main() {
  uint v = indices[gl_VertexIndex];
  colour = vertices[2 * v + 1];
  gl_Position = pc.viewProj * vec4(vertices[2 * v].xyz, 1.0);
}
