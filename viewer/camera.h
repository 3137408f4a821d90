#pragma once
// The viewer's two cameras: an orbiting perspective camera for looking at the garment, and the
// orthographic front view that outline strokes are drawn over (engine/sketch.h's frame: camera on
// +Z looking toward -Z, image x = body +X, image y = body +Y).
//
// Window coordinates are GLFW's: pixels, origin at the top left, y down, fractional values allowed.
// Matrices map world (metres, Y up) to Vulkan clip space (y down, depth 0..1).
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mesh.h"

namespace gs::viewer {

struct OrbitCamera {
  glm::vec3 target{0.0f, 1.0f, 0.0f}; // the point orbited, metres
  float yaw = 0.0f;                   // radians about +Y; 0 looks from +Z (the front)
  float pitch = 0.0f;                 // radians above the horizontal, kept within +-85 degrees
  float distance = 3.0f;              // metres from target
  float fovY = 0.6f;                  // radians

  glm::vec3 eye() const;
  glm::mat4 viewProj(float aspect) const;
  // Drag by (dx, dy) window pixels: orbit turns 0.01 radian per pixel; pan moves the target in the
  // view plane by the distance the drag covers at the target's depth (window height `h`).
  void orbit(float dx, float dy);
  void pan(float dx, float dy, float h);
  // Scroll by `steps` (positive = closer): the distance shrinks by 10% per step.
  void zoom(float steps);
};

// The orthographic front view: `centre` (body x, y metres) at the window's centre, `halfHeight`
// metres from the centre to the top edge. With `back` it is the back view: the camera on -Z
// looking toward +Z, so body +x (the character's left) is on the image's left; toSketch and
// toWindow still speak body (x, y), as sketch files store back strokes.
struct FrontView {
  glm::vec2 centre{0.0f, 1.0f};
  float halfHeight = 1.0f;
  bool back = false;

  // Shows world z in [zBack, zFront] (zFront > zBack), nearer the camera in front.
  glm::mat4 viewProj(float aspect, float zFront, float zBack) const;
  // Window pixel (x, y) of a window w x h to body (x, y) metres, and back.
  glm::vec2 toSketch(glm::vec2 window, glm::vec2 size) const;
  glm::vec2 toWindow(glm::vec2 sketch, glm::vec2 size) const;
  float metresPerPixel(glm::vec2 size) const { return 2.0f * halfHeight / size.y; }
  void pan(float dx, float dy, glm::vec2 size);
  void zoom(float steps); // as OrbitCamera::zoom, about the centre
};

// Both cameras framed on `bounds` (the body): the whole body in view, from the front.
OrbitCamera frontOrbit(const Bounds& bounds);
FrontView frontView(const Bounds& bounds);

} // namespace gs::viewer
