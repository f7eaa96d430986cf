// A lone compact ball against its exact sphere (tests/data/reference/README.md): second-order
// convergence of vertex distance, area and volume; two balls merge closer than 1.608 R.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "surface/marching_cubes.hpp"

namespace fluidcast::surface {
namespace {

struct SphereError {
  double max_distance = 0, area_error = 0, volume_error = 0, h = 0, r_star = 0, max_normal_deg = 0;
};

SphereError measure(float iso, int cells, float radius) {
  const Metaball ball{0.5013f, 0.4987f, 0.5031f, radius};  // off-lattice centre
  const FieldFunction field;
  FieldLattice lattice = FieldLattice::covering({&ball, 1}, field, Aabb{}, cells);
  lattice.sample({&ball, 1}, field);
  const TriangleMesh mesh = extract_isosurface(lattice, iso);
  SphereError e;
  e.h = lattice.spacing();
  e.r_star = field.lone_ball_surface_radius(radius, iso);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const auto& p = mesh.vertices[v];
    const double dx = p[0] - ball.x, dy = p[1] - ball.y, dz = p[2] - ball.z;
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    e.max_distance = std::max(e.max_distance, std::abs(r - e.r_star));
    const auto& n = mesh.normals[v];
    const double c = (n[0] * dx + n[1] * dy + n[2] * dz) / r;
    e.max_normal_deg = std::max(e.max_normal_deg, std::acos(std::min(1.0, c)) * 180.0 / std::numbers::pi);
  }
  const double exact_area = 4.0 * std::numbers::pi * e.r_star * e.r_star;
  const double exact_volume = 4.0 / 3.0 * std::numbers::pi * e.r_star * e.r_star * e.r_star;
  e.area_error = std::abs(mesh.area() - exact_area) / exact_area;
  e.volume_error = std::abs(mesh.enclosed_volume() - exact_volume) / exact_volume;
  return e;
}

class SphereAccuracy : public ::testing::TestWithParam<float> {};

TEST_P(SphereAccuracy, ErrorsAreWithinTheReferenceBoundsAndConvergeAtSecondOrder) {
  const float iso = GetParam();
  const float radius = 0.25f;
  const SphereError coarse = measure(iso, 40, radius);
  const SphereError fine = measure(iso, 80, radius);
  for (const SphereError& e : {coarse, fine}) {
    ASSERT_GE(e.r_star / e.h, 4.0);
    const double ratio2 = (e.h / e.r_star) * (e.h / e.r_star);
    EXPECT_LE(e.max_distance, 0.2 * e.h * e.h / e.r_star) << "h " << e.h;
    EXPECT_LE(e.area_error, 0.4 * ratio2);
    EXPECT_LE(e.volume_error, 0.8 * ratio2);
    EXPECT_LE(e.max_normal_deg, 5.0) << "gradient normals are accurate";
  }
  const double order = coarse.max_distance / fine.max_distance;
  EXPECT_GE(order, 3.2);
  EXPECT_LE(order, 4.8);
}

INSTANTIATE_TEST_SUITE_P(IsoLevels, SphereAccuracy, ::testing::Values(0.2f, 0.25f, 0.5f, 0.8f));

int components_for_two_balls(float distance_in_R) {
  const FieldFunction field;
  const float a = 0.1f;
  const float support = field.support_radius(a);
  const std::vector<Metaball> balls{{0.5f - 0.5f * distance_in_R * support, 0.5f, 0.5f, a},
                                    {0.5f + 0.5f * distance_in_R * support, 0.5f, 0.5f, a}};
  FieldLattice lattice = FieldLattice::covering(balls, field, Aabb{}, 160);
  lattice.sample(balls, field);
  const MeshTopology topo = extract_isosurface(lattice, 0.25f).topology();
  EXPECT_TRUE(topo.watertight);
  EXPECT_EQ(topo.euler_characteristic, 2 * topo.components);
  return topo.components;
}

TEST(TwoBalls, MergeBelow1608RAndStayApartBeyond2R) {
  EXPECT_EQ(components_for_two_balls(1.50f), 1);
  EXPECT_EQ(components_for_two_balls(1.58f), 1);
  EXPECT_EQ(components_for_two_balls(1.64f), 2);
  EXPECT_EQ(components_for_two_balls(2.05f), 2);
}

TEST(TwoBalls, BeyondTwoRadiiEachIsTheExactSphere) {
  const FieldFunction field;
  const float a = 0.08f;
  const float support = field.support_radius(a);
  const std::vector<Metaball> balls{{0.5f - 1.05f * support, 0.5f, 0.5f, a}, {0.5f + 1.05f * support, 0.5f, 0.5f, a}};
  FieldLattice lattice = FieldLattice::covering(balls, field, Aabb{}, 100);
  lattice.sample(balls, field);
  const TriangleMesh mesh = extract_isosurface(lattice, 0.25f);
  const double h = lattice.spacing();
  for (const auto& p : mesh.vertices) {
    const auto& b = p[0] < 0.5f ? balls[0] : balls[1];
    const double r = std::sqrt((p[0] - b.x) * (p[0] - b.x) + (p[1] - b.y) * (p[1] - b.y) + (p[2] - b.z) * (p[2] - b.z));
    EXPECT_NEAR(r, a, 0.2 * h * h / a);
  }
}

}  // namespace
}  // namespace fluidcast::surface
