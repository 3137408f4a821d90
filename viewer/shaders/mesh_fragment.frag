// Mesh fragment stage: two-sided Lambert shading with a light that follows the camera (a key
// from above and to the right of the eye) plus ambient; back faces shade a little darker.
// Bindings: none (push constants only). Output: linear RGBA (the swapchain encodes sRGB).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "viewer_shared.h"

layout(location = 0) in vec3 worldPosition;
layout(location = 1) in vec3 worldNormal;
layout(location = 0) out vec4 outColour;

void main() {
  vec3 toEye = pc.eye.w > 0.5 ? normalize(pc.eye.xyz - worldPosition) : normalize(pc.eye.xyz);
  vec3 n = length(worldNormal) > 0.0 ? normalize(worldNormal) : toEye;
  float side = 1.0;
  if (dot(n, toEye) < 0.0) {
    n = -n;
    side = 0.8;
  }
  vec3 right = normalize(cross(vec3(0.0, 1.0, 0.0), toEye) + vec3(1e-4, 0.0, 0.0));
  vec3 light = normalize(toEye + 0.6 * vec3(0.0, 1.0, 0.0) + 0.4 * right);
  float diffuse = max(dot(n, light), 0.0);
  float shade = side * (0.28 + 0.72 * diffuse);
  outColour = vec4(pc.colour.rgb * shade, pc.colour.a);
}
