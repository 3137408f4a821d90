// The viewer's cameras (camera.h). Vulkan's clip space has y down and depth in [0, 1], so the
// projections are built for that directly instead of flipping an OpenGL matrix afterwards.
#include "camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace gs::viewer {
namespace {

constexpr float kMaxPitch = 1.4835f; // 85 degrees

// glm's right-handed, zero-to-one projections with the y axis flipped for Vulkan.
glm::mat4 flipY(glm::mat4 m) {
  m[0][1] = -m[0][1];
  m[1][1] = -m[1][1];
  m[2][1] = -m[2][1];
  m[3][1] = -m[3][1];
  return m;
}

} // namespace

glm::vec3 OrbitCamera::eye() const {
  glm::vec3 dir{std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch)};
  return target + distance * dir;
}

glm::mat4 OrbitCamera::viewProj(float aspect) const {
  glm::mat4 view = glm::lookAtRH(eye(), target, glm::vec3(0.0f, 1.0f, 0.0f));
  float nearZ = std::max(0.01f, distance * 0.02f);
  float farZ = distance * 20.0f + 10.0f;
  return flipY(glm::perspectiveRH_ZO(fovY, aspect, nearZ, farZ)) * view;
}

void OrbitCamera::orbit(float dx, float dy) {
  yaw -= dx * 0.01f;
  pitch = std::clamp(pitch + dy * 0.01f, -kMaxPitch, kMaxPitch);
}

void OrbitCamera::pan(float dx, float dy, float h) {
  glm::vec3 forward = glm::normalize(target - eye());
  glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f)));
  glm::vec3 up = glm::cross(right, forward);
  float metresPerPixel = 2.0f * distance * std::tan(fovY * 0.5f) / std::max(h, 1.0f);
  target += (-dx * right + dy * up) * metresPerPixel;
}

void OrbitCamera::zoom(float steps) {
  distance = std::clamp(distance * std::pow(0.9f, steps), 0.05f, 100.0f);
}

glm::mat4 FrontView::viewProj(float aspect, float zFront, float zBack) const {
  float halfWidth = halfHeight * aspect;
  // The camera sits on the front plane z = zFront looking toward -Z, so view depth zFront - z
  // runs from 0 there to zFront - zBack at the back plane.
  // From the back the camera sits on z = zBack looking toward +Z (view depth z - zBack).
  glm::mat4 view = back ? glm::lookAtRH(glm::vec3(centre, zBack), glm::vec3(centre, zBack + 1.0f),
                                        glm::vec3(0.0f, 1.0f, 0.0f))
                        : glm::lookAtRH(glm::vec3(centre, zFront), glm::vec3(centre, zFront - 1.0f),
                                        glm::vec3(0.0f, 1.0f, 0.0f));
  return flipY(glm::orthoRH_ZO(-halfWidth, halfWidth, -halfHeight, halfHeight, 0.0f,
                               zFront - zBack)) *
         view;
}

glm::vec2 FrontView::toSketch(glm::vec2 window, glm::vec2 size) const {
  float s = metresPerPixel(size);
  float mirror = back ? -1.0f : 1.0f;
  return {centre.x + mirror * (window.x - 0.5f * size.x) * s,
          centre.y - (window.y - 0.5f * size.y) * s};
}

glm::vec2 FrontView::toWindow(glm::vec2 sketch, glm::vec2 size) const {
  float s = metresPerPixel(size);
  float mirror = back ? -1.0f : 1.0f;
  return {0.5f * size.x + mirror * (sketch.x - centre.x) / s,
          0.5f * size.y - (sketch.y - centre.y) / s};
}

void FrontView::pan(float dx, float dy, glm::vec2 size) {
  float s = metresPerPixel(size);
  centre += glm::vec2((back ? dx : -dx) * s, dy * s);
}

void FrontView::zoom(float steps) {
  halfHeight = std::clamp(halfHeight * std::pow(0.9f, steps), 0.02f, 50.0f);
}

OrbitCamera frontOrbit(const Bounds& bounds) {
  OrbitCamera camera;
  camera.target = bounds.centre();
  float half = 0.55f * std::max(bounds.extent().y, bounds.extent().x * 0.6f);
  camera.distance = half / std::tan(camera.fovY * 0.5f) + 0.5f * bounds.extent().z;
  return camera;
}

FrontView frontView(const Bounds& bounds) {
  FrontView view;
  view.centre = {bounds.centre().x, bounds.centre().y};
  view.halfHeight = 0.55f * std::max(bounds.extent().y, bounds.extent().x * 0.6f);
  return view;
}

} // namespace gs::viewer
