#include "render/radius_check.hpp"

#include <cmath>

namespace fluidcast::render {

RadiusCheck check_metaball_radius(const surface::FieldFunction& field, float iso_level, float radius, float cell) {
  // The lone ball's surface radius is proportional to its radius for every field function.
  const float surface_per_metre = field.lone_ball_surface_radius(1.0f, iso_level);
  if (!(surface_per_metre > 0) || !(cell > 0)) return {};
  RadiusCheck check;
  check.smallest = 0.5f * std::sqrt(3.0f) * cell / surface_per_metre;
  check.draws = radius >= check.smallest;
  return check;
}

RadiusCheck check_screen_space_radius(float drawn_per_metre, float radius, float distance, float fov_y_degrees,
                                      int height_px) {
  if (!(drawn_per_metre > 0) || !(distance > 0) || height_px <= 0) return {};
  // Metres per pixel at `distance`: the view's height there over its rows.
  const float metres_per_pixel =
      2.0f * distance * std::tan(0.5f * fov_y_degrees * 3.14159265f / 180.0f) / static_cast<float>(height_px);
  RadiusCheck check;
  check.smallest = 0.5f * metres_per_pixel / drawn_per_metre;  // a pixel across
  check.draws = radius >= check.smallest;
  return check;
}

}  // namespace fluidcast::render
