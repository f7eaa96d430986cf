#pragma once
/// A camera orbiting a target (the domain's centre) at a distance; the default turns at a
/// constant angular speed like the report's video. Aspect ratio comes from the viewport.

#include <glm/glm.hpp>

namespace fluidcast::render {

/// Orbit camera: azimuth around +y, elevation above the xz plane, distance to the target.
class OrbitCamera {
 public:
  /// Vertical field of view.
  static constexpr float kFieldOfViewDegrees = 40.0f;
  /// Frames a box: its bounding sphere just fits the vertical field of view (landscape windows).
  void frame_box(glm::vec3 box_min, glm::vec3 box_max);
  /// Back to the framing of the last frame_box call.
  void reset();
  /// Advances the automatic orbit by `seconds` (when orbiting).
  void advance(double seconds);
  /// Mouse drag in pixels: rotates.
  void drag(double dx, double dy);
  /// Scroll steps: zooms (positive = closer).
  void zoom(double steps);

  [[nodiscard]] glm::mat4 view() const;
  [[nodiscard]] glm::mat4 projection(float aspect) const;
  [[nodiscard]] glm::vec3 position() const;

  bool orbiting = true;
  /// Radians per second of the automatic orbit.
  float orbit_speed = 0.35f;
  float azimuth = 0.6f;
  float elevation = 0.45f;
  float distance = 2.5f;
  glm::vec3 target{0.5f, 0.5f, 0.5f};

 private:
  float home_distance_ = 2.5f;
  glm::vec3 home_target_{0.5f, 0.5f, 0.5f};
};

}  // namespace fluidcast::render
