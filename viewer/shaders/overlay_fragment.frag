// Overlay fragment stage: the interpolated vertex colour (linear RGBA). Bindings: none.
// Output: linear RGBA, blended over the scene.
#version 450
layout(location = 0) in vec4 colour;
layout(location = 0) out vec4 outColour;

void main() {
  outColour = colour;
}
