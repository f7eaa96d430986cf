// Field functions: the compact kernel's lone-ball radius, continuity at the cut-off.
#include <gtest/gtest.h>

#include <cmath>

#include <algorithm>
#include <vector>

#include "surface/field_function.hpp"
#include "surface/field_lattice.hpp"

namespace fluidcast::surface {
namespace {

TEST(FieldFunction, CompactLoneBallShowsAtItsRadiusForIso025) {
  const FieldFunction field;  // R = sqrt(2) a
  const float a = 0.05f;
  EXPECT_NEAR(field.value(a * a, a), 0.25f, 1e-6f);
  EXPECT_NEAR(field.lone_ball_surface_radius(a, 0.25f), a, 1e-6f);
  EXPECT_FLOAT_EQ(field.value(0, a), 1.0f);
  EXPECT_EQ(field.value(2.0001f * a * a, a), 0.0f);
}

TEST(FieldFunction, SurfaceRadiusIsWhereTheFieldEqualsIso) {
  for (FieldKind kind : {FieldKind::compact, FieldKind::inverse_square, FieldKind::inverse_linear}) {
    const FieldFunction field{kind};
    for (float iso : {0.2f, 0.25f, 0.5f, 0.8f}) {
      const float r = field.lone_ball_surface_radius(0.1f, iso);
      EXPECT_NEAR(field.value(r * r, 0.1f), iso, 1e-4f) << field_kind_name(kind) << " iso " << iso;
    }
  }
}

TEST(FieldFunction, InverseFieldsAreContinuousAtTheCutoff) {
  for (FieldKind kind : {FieldKind::inverse_square, FieldKind::inverse_linear}) {
    const FieldFunction field{kind};
    const float rc = field.support_radius(0.1f);
    EXPECT_NEAR(field.value(rc * rc * 0.9999f, 0.1f), 0.0f, 1e-4f);
    EXPECT_EQ(field.value(rc * rc, 0.1f), 0.0f);
    EXPECT_TRUE(std::isfinite(field.value(0.0f, 0.1f)));
  }
}

TEST(FieldFunction, NamesRoundTrip) {
  FieldKind k{};
  EXPECT_TRUE(parse_field_kind("inverse_square", k));
  EXPECT_EQ(k, FieldKind::inverse_square);
  EXPECT_FALSE(parse_field_kind("gaussian", k));
}

}  // namespace
}  // namespace fluidcast::surface

namespace fluidcast::surface {
namespace {

// A lattice re-used frame after frame (the renderer's) holds exactly what a fresh one would: the
// new geometry, zeros before sampling, and after sampling the same values, whatever the previous
// frame left in the storage.
TEST(FieldLattice, ResetGivesWhatAFreshLatticeGives) {
  const FieldFunction field;
  const std::vector<Metaball> first{{0.3f, 0.4f, 0.5f, 0.1f}, {0.6f, 0.5f, 0.5f, 0.12f}};
  const std::vector<Metaball> second{{0.7f, 0.2f, 0.3f, 0.08f}};
  FieldLattice reused = FieldLattice::covering(first, field, Aabb{}, 40);
  reused.sample(first, field);
  for (const auto& balls : {second, first, std::vector<Metaball>{}}) {
    const LatticeGeometry g = FieldLattice::covering_geometry(balls, field, Aabb{}, 40);
    reused.reset(g);
    FieldLattice fresh = FieldLattice::covering(balls, field, Aabb{}, 40);
    ASSERT_EQ(reused.points(), fresh.points());
    ASSERT_EQ(reused.origin(), fresh.origin());
    ASSERT_EQ(reused.spacing(), fresh.spacing());
    ASSERT_EQ(reused.empty(), balls.empty());
    for (const float v : reused.values()) ASSERT_EQ(v, 0.0f);
    reused.sample(balls, field);
    fresh.sample(balls, field);
    ASSERT_TRUE(std::equal(reused.values().begin(), reused.values().end(), fresh.values().begin(), fresh.values().end()));
  }
}

// Closing the boundary zeroes exactly the points on the lattice's six faces and leaves every other
// value as the open sample has it; the balls here reach past every face.
TEST(FieldLattice, ClosingTheBoundaryZeroesTheFacesOnly) {
  const FieldFunction field;
  const std::vector<Metaball> balls{{0.02f, 0.5f, 0.5f, 0.2f}, {0.98f, 0.02f, 0.98f, 0.2f}, {0.5f, 0.98f, 0.02f, 0.2f},
                                    {0.5f, 0.5f, 0.5f, 0.45f}};
  for (const int grid : {2, 3, 17}) {
    FieldLattice open = FieldLattice::covering(balls, field, Aabb{}, grid);
    FieldLattice closed = FieldLattice::covering(balls, field, Aabb{}, grid);
    open.sample(balls, field, false);
    closed.sample(balls, field, true);
    const auto p = open.points();
    std::size_t faces = 0, nonzero_faces = 0;
    for (int k = 0; k < p[2]; ++k) {
      for (int j = 0; j < p[1]; ++j) {
        for (int i = 0; i < p[0]; ++i) {
          const bool face = i == 0 || j == 0 || k == 0 || i == p[0] - 1 || j == p[1] - 1 || k == p[2] - 1;
          faces += face ? 1 : 0;
          nonzero_faces += face && open.at(i, j, k) != 0.0f ? 1 : 0;
          ASSERT_EQ(closed.at(i, j, k), face ? 0.0f : open.at(i, j, k)) << "grid " << grid << " at " << i << ", " << j << ", " << k;
        }
      }
    }
    EXPECT_GT(nonzero_faces, faces / 4) << "grid " << grid << ": the open field reaches the faces";
  }
}

}  // namespace
}  // namespace fluidcast::surface
