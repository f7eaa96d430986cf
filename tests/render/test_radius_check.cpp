// The radius checks against the lattice itself: a lone ball at the worst place (a cell's centre,
// sqrt(3)/2 cell from its nearest lattice points) puts a lattice point above the iso level at the
// smallest radius the check names, and none just below it, for each field function.
#include <gtest/gtest.h>

#include <cmath>

#include "render/radius_check.hpp"

namespace fluidcast::render {
namespace {

/// The largest field value over the 8 lattice points around a ball at the centre of a cell.
float best_lattice_value(const surface::FieldFunction& field, float radius, float cell) {
  const float half = 0.5f * cell;
  return field.value(3.0f * half * half, radius);  // all 8 corners are equally far
}

TEST(RadiusCheck, MetaballSmallestRadiusIsWhereTheWorstPlacedBallReachesALatticePoint) {
  const float cell = 0.0125f, iso = 0.25f;
  for (const auto kind : {surface::FieldKind::compact, surface::FieldKind::inverse_square,
                          surface::FieldKind::inverse_linear}) {
    surface::FieldFunction field;
    field.kind = kind;
    const RadiusCheck check = check_metaball_radius(field, iso, 1e-5f, cell);
    EXPECT_FALSE(check.draws) << "1e-5 m on a 0.0125 m lattice";
    ASSERT_GT(check.smallest, 0.0f);
    EXPECT_GE(best_lattice_value(field, check.smallest * 1.001f, cell), iso) << static_cast<int>(kind);
    EXPECT_LT(best_lattice_value(field, check.smallest * 0.999f, cell), iso) << static_cast<int>(kind);
    EXPECT_TRUE(check_metaball_radius(field, iso, check.smallest * 1.001f, cell).draws);
  }
  // The compact default: a lone ball's surface is its radius at iso 0.25, so sqrt(3)/2 cell.
  EXPECT_NEAR(check_metaball_radius({}, iso, 0.01f, cell).smallest, 0.5f * std::sqrt(3.0f) * cell, 1e-6f);
}

TEST(RadiusCheck, ScreenSpaceSmallestRadiusIsAPixelAcross) {
  // 40 degrees, 480 rows, 2.5 m away: the view is 2 * 2.5 * tan(20 deg) = 1.82 m high.
  const float metres_per_pixel = 2.0f * 2.5f * std::tan(20.0f * 3.14159265f / 180.0f) / 480.0f;
  const RadiusCheck check = check_screen_space_radius(1.0f, 1e-5f, 2.5f, 40.0f, 480);
  EXPECT_FALSE(check.draws);
  EXPECT_NEAR(check.smallest, 0.5f * metres_per_pixel, 1e-7f);
  // Drawn twice their radius, spheres need half the radius; twice as far, twice the radius.
  EXPECT_NEAR(check_screen_space_radius(2.0f, 0.01f, 2.5f, 40.0f, 480).smallest, 0.25f * metres_per_pixel, 1e-7f);
  EXPECT_NEAR(check_screen_space_radius(1.0f, 0.01f, 5.0f, 40.0f, 480).smallest, metres_per_pixel, 1e-7f);
  EXPECT_TRUE(check_screen_space_radius(1.0f, 0.01f, 2.5f, 40.0f, 480).draws);
}

}  // namespace
}  // namespace fluidcast::render
