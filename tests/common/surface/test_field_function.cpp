// Field functions: the compact kernel's lone-ball radius, continuity at the cut-off.
#include <gtest/gtest.h>

#include <cmath>

#include "surface/field_function.hpp"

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
