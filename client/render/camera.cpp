#include "render/camera.hpp"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace fluidcast::render {

void OrbitCamera::frame_box(glm::vec3 box_min, glm::vec3 box_max) {
  home_target_ = 0.5f * (box_min + box_max);
  // The box's bounding sphere fits the vertical field of view with 5 % to spare, so the whole
  // domain stays in the picture at every orbit angle (1.25 diagonals cut a cube's corners off).
  const float radius = 0.5f * glm::length(box_max - box_min);
  home_distance_ = 1.05f * radius / std::sin(0.5f * glm::radians(kFieldOfViewDegrees));
  reset();
}

void OrbitCamera::reset() {
  target = home_target_;
  distance = home_distance_;
  azimuth = 0.6f;
  elevation = 0.45f;
}

void OrbitCamera::advance(double seconds) {
  if (orbiting) azimuth += orbit_speed * static_cast<float>(seconds);
}

void OrbitCamera::drag(double dx, double dy) {
  azimuth -= 0.01f * static_cast<float>(dx);
  elevation = std::clamp(elevation + 0.01f * static_cast<float>(dy), -1.5f, 1.5f);
}

void OrbitCamera::zoom(double steps) {
  distance = std::clamp(distance * std::pow(0.9f, static_cast<float>(steps)), 0.05f * home_distance_, 20.0f * home_distance_);
}

glm::vec3 OrbitCamera::position() const {
  const float c = std::cos(elevation);
  return target + distance * glm::vec3(c * std::sin(azimuth), std::sin(elevation), c * std::cos(azimuth));
}

glm::mat4 OrbitCamera::view() const { return glm::lookAt(position(), target, glm::vec3(0, 1, 0)); }

glm::mat4 OrbitCamera::projection(float aspect) const {
  return glm::perspective(glm::radians(kFieldOfViewDegrees), aspect > 0 ? aspect : 1.0f, 0.01f * distance, 10.0f * distance);
}

}  // namespace fluidcast::render
