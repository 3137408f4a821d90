// Loads the caller's image into both copies of level 0: Fixed pixels get value - offset, all
// others 0 (Free pixels start at the contour mean, which the offset removes).
// Bindings: 0 = image (R32F uniform texel buffer, PixelGrid layout), 1 = cls (R32UI uniform texel
// buffer), 2 = values (R32F storage texel buffer). Dispatch: threads (w, h).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform textureBuffer image;
layout(binding = 1) uniform utextureBuffer cls;
layout(binding = 2, r32f) uniform writeonly imageBuffer values;

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  if (id.x >= pc.level.x || id.y >= pc.level.y)
    return;
  uint p = padded(pc.level, int(id.x), int(id.y));
  float v = texelFetch(cls, int(p)).x == kFixed
                ? texelFetch(image, int(id.x + pc.level.x * id.y)).x - pc.params.y
                : 0.0;
  imageStore(values, int(pc.select.x + p - pc.level.w), vec4(v));
  imageStore(values, int(pc.select.y + p - pc.level.w), vec4(v));
}
