// Mesh vertex stage: reads vertex gl_VertexIndex (position, normal; an indexed draw gives the
// index buffer's value) from storage and projects it. Bindings: 0 = vertices (2 vec4 each).
// Draw rule: vkCmdDrawIndexed(indexCount) with uint32 indices, triangle list.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "viewer_shared.h"

layout(std430, set = 0, binding = 0) readonly buffer Vertices {
  vec4 vertices[];
};

layout(location = 0) out vec3 worldPosition;
layout(location = 1) out vec3 worldNormal;

void main() {
  uint v = uint(gl_VertexIndex); // the index buffer's value in an indexed draw
  worldPosition = vertices[2 * v].xyz;
  worldNormal = vertices[2 * v + 1].xyz;
  gl_Position = pc.viewProj * vec4(worldPosition, 1.0);
}
