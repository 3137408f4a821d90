// Mesh vertex stage: pulls corner gl_VertexIndex's vertex (position, normal) through the index
// buffer and projects it. Bindings: 0 = vertices (2 vec4 each), 1 = indices (uint).
// Draw rule: vkCmdDraw(indexCount), triangle list.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "viewer_shared.h"

layout(std430, set = 0, binding = 0) readonly buffer Vertices {
  vec4 vertices[];
};
layout(std430, set = 0, binding = 1) readonly buffer Indices {
  uint indices[];
};

layout(location = 0) out vec3 worldPosition;
layout(location = 1) out vec3 worldNormal;

void main() {
  uint v = indices[gl_VertexIndex];
  worldPosition = vertices[2 * v].xyz;
  worldNormal = vertices[2 * v + 1].xyz;
  gl_Position = pc.viewProj * vec4(worldPosition, 1.0);
}
