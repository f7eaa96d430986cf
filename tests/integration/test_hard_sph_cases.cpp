// Hard cases for the solver that no issue named: over-packed fluid, a domain a few particles
// wide, a very viscous fluid, a block dropped from high above. Every frame of every case must
// stay finite, inside the domain, with bounded speed and density.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "scene/scene.hpp"
#include "sph/solver.hpp"

namespace fluidcast::sph {
namespace {

constexpr float kGravity = 9.81f;

/// The worst of one frame.
struct FrameExtremes {
  bool finite = true;
  bool inside = true;
  double max_speed = 0;
  double max_density_ratio = 0;
  double mean_speed = 0;
  float max_x = 0;
};

FrameExtremes extremes_of(const Solver& solver, const Box3f& domain) {
  FrameExtremes e;
  const double rho0 = solver.parameters().rest_density;
  const float eps = 1e-5f;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    const float x = solver.x()[i], y = solver.y()[i], z = solver.z()[i];
    const float vx = solver.vx()[i], vy = solver.vy()[i], vz = solver.vz()[i];
    const float rho = solver.densities()[i];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(vx) || !std::isfinite(vy) ||
        !std::isfinite(vz) || !std::isfinite(rho) || !std::isfinite(solver.pressures()[i]))
      e.finite = false;
    if (x < domain.min.x - eps || x > domain.max.x + eps || y < domain.min.y - eps || y > domain.max.y + eps ||
        z < domain.min.z - eps || z > domain.max.z + eps)
      e.inside = false;
    const double speed = std::sqrt(double(vx) * vx + double(vy) * vy + double(vz) * vz);
    e.max_speed = std::max(e.max_speed, speed);
    e.mean_speed += speed;
    e.max_density_ratio = std::max(e.max_density_ratio, rho / rho0);
    e.max_x = std::max(e.max_x, x);
  }
  if (solver.size() > 0) e.mean_speed /= static_cast<double>(solver.size());
  return e;
}

/// Bounds one case must hold on every frame after `settle_frames` (density) or always (the rest).
struct Bounds {
  double max_speed = 0;
  double max_density_ratio = 0;
  int settle_frames = 0;
};

/// Runs `frames` frames, checking the bounds on each; returns the last frame's extremes.
FrameExtremes run_checked(Solver& solver, const scene::Scene& s, int frames, const Bounds& bounds) {
  FrameExtremes last;
  for (int f = 0; f < frames; ++f) {
    solver.advance_frame();
    last = extremes_of(solver, s.domain);
    const std::string where = s.name + " frame " + std::to_string(f + 1) + " t=" + std::to_string(solver.time());
    EXPECT_TRUE(last.finite) << where;
    EXPECT_TRUE(last.inside) << where;
    EXPECT_LE(last.max_speed, bounds.max_speed) << where;
    if (f >= bounds.settle_frames) {
      EXPECT_LE(last.max_density_ratio, bounds.max_density_ratio) << where;
    }
    if (!last.finite || ::testing::Test::HasFailure()) break;
  }
  return last;
}

/// The built-in dam break made small: spacing 0.02 m, the given domain and one block.
scene::Scene small_scene(const std::string& name, Box3f domain, Box3f block) {
  scene::Scene s = scene::load_scene("dam_break");
  s.solver = scene::SolverKind::Wcsph;  // the WCSPH hard cases (docs/STABILITY.md)
  s.name = name;
  s.particle_spacing = 0.02f;
  s.domain = domain;
  s.blocks = {scene::FluidBlock{block, {}}};
  s.frame_rate = 30.0f;
  return s;
}

double free_fall_speed(double height) { return std::sqrt(2.0 * kGravity * height); }

TEST(HardSphCase, FluidPackedTwiceAsDenseAsRestSpreadsWithoutBlowingUp) {
  // A cube of 6^3 particles at spacing dx / 2^(1/3): twice the rest density inside.
  scene::Scene s = small_scene("packed_twice", {{0, 0, 0}, {0.3f, 0.3f, 0.3f}}, {{0, 0, 0}, {0, 0, 0}});
  s.blocks.clear();
  const float packed = s.particle_spacing / std::cbrt(2.0f);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i)
        s.particles.push_back({{0.1f + (static_cast<float>(i) + 0.5f) * packed, (static_cast<float>(j) + 0.5f) * packed,
                                0.1f + (static_cast<float>(k) + 0.5f) * packed},
                               {}});
  Solver solver(s, 1);
  // The set-up really is over-packed: the interior starts near 2 rho0.
  const FrameExtremes start = extremes_of(solver, s.domain);
  EXPECT_GT(start.max_density_ratio, 1.7);
  const double c = solver.parameters().speed_of_sound;
  const FrameExtremes end = run_checked(solver, s, 15, {c, 1.25, 5});
  // It expanded: after 0.5 s nothing is packed any more.
  EXPECT_LT(end.max_density_ratio, 1.25);
}

class HardSphNarrowShaft : public ::testing::TestWithParam<scene::BoundaryModel> {};

TEST_P(HardSphNarrowShaft, DomainThreeParticlesWideKeepsAColumnBounded) {
  // A column 3 x 10 x 3 particles in a shaft exactly 3 particles wide.
  scene::Scene s = small_scene("narrow_shaft", {{0, 0, 0}, {0.06f, 0.3f, 0.06f}}, {{0, 0, 0}, {0.06f, 0.2f, 0.06f}});
  s.boundary.model = GetParam();
  Solver solver(s, 1);
  ASSERT_EQ(solver.size(), 90u);
  const double c = solver.parameters().speed_of_sound;
  const FrameExtremes end = run_checked(solver, s, 15, {0.5 * c, 1.3, 0});
  std::printf("narrow shaft %s: mean speed %.3f m/s, max %.3f m/s, max rho/rho0 %.3f\n",
              GetParam() == scene::BoundaryModel::BouncingBox ? "bouncing box" : "boundary particles", end.mean_speed,
              end.max_speed, end.max_density_ratio);
}

INSTANTIATE_TEST_SUITE_P(BothWalls, HardSphNarrowShaft,
                         ::testing::Values(scene::BoundaryModel::BouncingBox, scene::BoundaryModel::BoundaryParticles),
                         [](const ::testing::TestParamInfo<scene::BoundaryModel>& p) {
                           return p.param == scene::BoundaryModel::BouncingBox ? std::string("bouncing_box")
                                                                                : std::string("boundary_particles");
                         });

TEST(HardSphCase, VeryViscousFluidStaysBoundedAndFlowsSlowerThanWater) {
  const Box3f domain{{0, 0, 0}, {0.6f, 0.3f, 0.08f}};
  const Box3f column{{0, 0, 0}, {0.1f, 0.2f, 0.08f}};
  scene::Scene water = small_scene("dam_water", domain, column);
  scene::Scene honey = water;
  honey.name = "dam_viscous";
  honey.physics.viscosity = 5.0f;  // Monaghan alpha, 250 x the default
  Solver water_solver(water, 1), honey_solver(honey, 1);
  const double v_fall = free_fall_speed(0.2);
  const FrameExtremes w = run_checked(water_solver, water, 8, {2.0 * v_fall, 1.2, 0});
  const FrameExtremes h = run_checked(honey_solver, honey, 8, {2.0 * v_fall, 1.2, 0});
  // After 0.27 s the viscous front is behind the water front, and it moves slower.
  EXPECT_LT(h.max_x, w.max_x);
  EXPECT_LT(h.mean_speed, w.mean_speed);
}

TEST(HardSphCase, BlockDroppedFromHighAboveSurvivesTheImpact) {
  // A 0.1 m cube released 1 m above the floor: impact at about 4.4 m/s.
  const scene::Scene s = small_scene("high_drop", {{0, 0, 0}, {0.4f, 1.2f, 0.4f}},
                                     {{0.15f, 1.0f, 0.15f}, {0.25f, 1.1f, 0.25f}});
  Solver solver(s, 1);
  const double v_impact = free_fall_speed(1.1);
  const double c = solver.parameters().speed_of_sound;
  // 0.8 s: the fall takes 0.45 s, then the impact and the splash. Splash jets may outrun the
  // impact, but stay far from the speed-of-sound clamp.
  const FrameExtremes end = run_checked(solver, s, 24, {0.5 * c, 1.3, 0});
  std::printf("high drop: mean speed %.3f m/s, max %.3f m/s (impact %.3f), max rho/rho0 %.3f\n", end.mean_speed,
              end.max_speed, v_impact, end.max_density_ratio);
  // The splash spends its energy: on average the fluid is slower than at impact.
  EXPECT_LT(end.mean_speed, 0.5 * v_impact);
}

}  // namespace
}  // namespace fluidcast::sph
