#pragma once
/// Whether a scene's ball radius can show at all. A metaball surface exists only where the
/// lattice samples the field above the iso level: a lone ball whose surface is smaller than half
/// a cell's diagonal can fall between lattice points and vanish, and far below that none shows
/// (render.particle_radius 1e-5 drew an empty box, #32). A screen-space sphere under half a pixel
/// across covers no pixel centre. Each check gives the smallest radius that always draws, for
/// the warning that names it.

#include "surface/field_function.hpp"

namespace fluidcast::render {

struct RadiusCheck {
  /// Every lone ball of the radius shows.
  bool draws = true;
  /// The smallest radius for which that holds, m.
  float smallest = 0;
};

/// Metaballs on a lattice of `cell` m: a lone ball shows for sure when its surface radius at
/// `iso_level` reaches sqrt(3)/2 cell (every point is that close to some lattice point).
[[nodiscard]] RadiusCheck check_metaball_radius(const surface::FieldFunction& field, float iso_level, float radius,
                                                float cell);

/// Screen-space spheres drawn `drawn_per_metre` times the ball radius, `distance` m from a camera
/// with vertical field of view `fov_y_degrees` on `height_px` rows: a sphere shows when it is at
/// least a pixel across.
[[nodiscard]] RadiusCheck check_screen_space_radius(float drawn_per_metre, float radius, float distance,
                                                    float fov_y_degrees, int height_px);

}  // namespace fluidcast::render
