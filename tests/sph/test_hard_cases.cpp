// Hard cases: each must stay finite, inside the domain, with bounded speed and density. The
// cases that must be stable also assert that no guard acted (the solver's counters); the
// violent ones assert what the solver did about them (steps cut, speeds limited, all counted).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sph/kernels.hpp"
#include "sph/solver.hpp"
#include "sph_test_scenes.hpp"

namespace fluidcast::sph {
namespace {

using testing::box_scene;
using testing::expect_no_repairs;
using testing::expect_sane;

const Box3f kUnitBox{{0, 0, 0}, {1, 1, 1}};

// The densest possible state: every particle on one point gives N m W(0).
double density_bound(const Solver& s) {
  const Kernels k(s.parameters().support_radius);
  return static_cast<double>(s.size()) * s.parameters().particle_mass * k.poly6(0.0f) /
             s.parameters().rest_density +
         1.0;
}

TEST(HardCases, ParticlesAtExactlyTheSamePosition) {
  auto scene = box_scene(kUnitBox, 0.05f);
  for (int i = 0; i < 50; ++i) scene.particles.push_back({{0.5f, 0.5f, 0.5f}, {}});
  for (int i = 0; i < 20; ++i) scene.particles.push_back({{0.5f, 0.52f, 0.5f}, {}});
  Solver solver(scene);
  const double limit = solver.parameters().speed_limit;
  for (int frame = 0; frame < 30; ++frame) {
    solver.advance_frame();
    expect_sane(solver, scene.domain, limit, density_bound(solver), "frame " + std::to_string(frame));
  }
  // Violent: coincident particles have no pressure gradient between them but huge ones with the
  // rest; the blast is cut to the speed limit, and counted. No particle becomes NaN.
  EXPECT_GT(solver.totals().repairs.speed_limited, 0u);
  EXPECT_EQ(solver.totals().repairs.non_finite, 0u);
}

TEST(HardCases, ParticlesExactlyOnWallsAndInCorners) {
  auto scene = box_scene(kUnitBox, 0.05f);
  scene.boundary.model = scene::BoundaryModel::BoundaryParticles;
  for (const float x : {0.0f, 1.0f})
    for (const float y : {0.0f, 1.0f})
      for (const float z : {0.0f, 1.0f}) scene.particles.push_back({{x, y, z}, {1.0f, -1.0f, 0.5f}});
  for (int i = 0; i <= 10; ++i) {
    const float t = 0.1f * static_cast<float>(i);
    scene.particles.push_back({{t, 0.0f, 0.5f}, {}});
    scene.particles.push_back({{0.0f, t, 0.5f}, {}});
    scene.particles.push_back({{1.0f, t, t}, {2.0f, 0, 0}});
  }
  for (const auto model : {scene::BoundaryModel::BoundaryParticles, scene::BoundaryModel::BouncingBox}) {
    scene.boundary.model = model;
    Solver solver(scene);
    const double limit = solver.parameters().speed_limit;
    for (int frame = 0; frame < 30; ++frame) {
      solver.advance_frame();
      expect_sane(solver, scene.domain, limit, density_bound(solver), "frame " + std::to_string(frame));
    }
    const auto& repairs = solver.totals().repairs;
    EXPECT_EQ(repairs.speed_limited, 0u);
    EXPECT_EQ(repairs.non_finite, 0u);
    // With the bouncing box the box is the wall and its contacts are not repairs. With wall
    // particles, these few scattered particles are below rest density, so WCSPH's wall pushes
    // them with no pressure and the bouncing box behind the wall holds them on the floor: counted
    // (about 16,600 clamps in 30 frames, docs/STABILITY.md), not hidden.
    if (model == scene::BoundaryModel::BouncingBox)
      EXPECT_EQ(repairs.positions_clamped, 0u);
    else
      EXPECT_GT(repairs.positions_clamped, 0u) << "the WCSPH wall holds sparse particles now: make this strict";
  }
}

TEST(HardCases, RequestedTimeStepFarBeyondCfl) {
  auto scene = box_scene(kUnitBox, 0.05f);
  scene.blocks.push_back({{{0, 0, 0}, {0.3f, 0.5f, 0.3f}}, {}});
  scene.time_stepping.max_time_step = 10.0f;  // seconds
  scene.frame_rate = 2.0f;                     // half-second frames
  Solver solver(scene);
  const auto& p = solver.parameters();
  for (int frame = 0; frame < 2; ++frame) {
    solver.advance_frame();
    const auto& stats = solver.last_frame_stats();
    EXPECT_LE(stats.max_dt, p.cfl_number * p.smoothing_length / p.speed_of_sound * (1 + 1e-9));
    EXPECT_GT(stats.substeps, 50);
    expect_sane(solver, scene.domain, p.speed_limit, 2.0, "frame " + std::to_string(frame));
    expect_no_repairs(solver, "frame " + std::to_string(frame));
  }
}

TEST(HardCases, OneParticleThrownAt100MetresPerSecond) {
  auto scene = box_scene(kUnitBox, 0.02f);
  scene.particles.push_back({{0.5f, 0.5f, 0.5f}, {100.0f, 0.0f, 0.0f}});
  scene.particles.push_back({{0.2f, 0.2f, 0.5f}, {}});
  scene.boundary.restitution = 0.5f;
  Solver solver(scene);
  // The derived speed of sound follows the fastest initial particle: 10 x 100 m/s.
  EXPECT_GE(solver.parameters().speed_of_sound, 1000.0f);
  for (int frame = 0; frame < 3; ++frame) {
    solver.advance_frame();
    // The walls only take energy away; gravity adds at most g t.
    expect_sane(solver, scene.domain, 100.0 * (1 + 1e-5) + 9.81 * solver.time(), 2.0,
                "frame " + std::to_string(frame));
    // c >= 1000 m/s keeps the limit far above 100 m/s: nothing is cut; the wall bounce is the
    // bouncing box's own job.
    expect_no_repairs(solver, "frame " + std::to_string(frame));
  }
  bool hit_wall = false;
  for (std::size_t i = 0; i < solver.size(); ++i)
    if (solver.ids()[i] == 0) hit_wall = std::abs(solver.vx()[i]) < 60.0f;
  EXPECT_TRUE(hit_wall) << "after 0.05 s at 100 m/s the particle has bounced off the wall";
}

TEST(HardCases, ThousandParticlesInsideOneSmoothingLength) {
  auto scene = box_scene(kUnitBox, 0.05f);
  std::mt19937 rng(5);
  const float l = 0.5f * scene.support_radius();
  std::uniform_real_distribution<float> u(0.5f - 0.5f * l, 0.5f + 0.5f * l);
  for (int i = 0; i < 1000; ++i) scene.particles.push_back({{u(rng), u(rng), u(rng)}, {}});
  Solver solver(scene);
  const double limit = solver.parameters().speed_limit;
  EXPECT_EQ(solver.last_frame_stats().substeps, 0) << "no frame advanced yet";
  for (int frame = 0; frame < 10; ++frame) {
    solver.advance_frame();
    expect_sane(solver, scene.domain, limit * (1 + 1e-6), density_bound(solver),
                "frame " + std::to_string(frame));
    // The step never collapses: the stability floor bounds the substeps per frame.
    EXPECT_LE(solver.last_frame_stats().substeps,
              static_cast<int>(1.0 / 60.0 / (0.4 * l / (2 * solver.parameters().speed_of_sound))) + 2);
  }
  // Violent: the clump's pressure throws particles beyond the speed limit, which cuts them, and
  // says so; none becomes NaN.
  EXPECT_GT(solver.totals().repairs.speed_limited, 0u);
  EXPECT_EQ(solver.totals().repairs.non_finite, 0u);
  // The clump has blown apart.
  double spread = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) spread = std::max<double>(spread, std::abs(solver.x()[i] - 0.5f));
  EXPECT_GT(spread, l);
}

TEST(HardCases, ZeroParticles) {
  auto scene = box_scene(kUnitBox, 0.05f);
  Solver solver(scene, 2);
  EXPECT_EQ(solver.size(), 0u);
  solver.advance_frame();
  solver.advance_frame();
  EXPECT_DOUBLE_EQ(solver.time(), 2.0 / 60.0);
  EXPECT_TRUE(solver.x().empty());
  EXPECT_EQ(solver.last_frame_stats().max_speed, 0.0);
}

TEST(HardCases, OneParticleFallsAndRestsOnTheFloor) {
  auto scene = box_scene(kUnitBox, 0.05f);
  scene.particles.push_back({{0.5f, 0.9f, 0.5f}, {}});
  Solver solver(scene);
  for (int frame = 0; frame < 90; ++frame) {
    solver.advance_frame();
    expect_sane(solver, scene.domain, 9.81 * solver.time() + 1e-3, 2.0, "frame " + std::to_string(frame));
    expect_no_repairs(solver, "frame " + std::to_string(frame));
  }
  EXPECT_FLOAT_EQ(solver.y()[0], 0.0f);  // free fall of 0.9 m takes 0.43 s; it has landed
}

TEST(HardCases, ColumnTenTimesTallerThanWide) {
  auto scene = box_scene({{0, 0, 0}, {0.3f, 0.45f, 0.3f}}, 0.01f);
  scene.blocks.push_back({{{0.13f, 0, 0.13f}, {0.17f, 0.4f, 0.17f}}, {}});
  Solver solver(scene);
  ASSERT_EQ(solver.size(), 4u * 40u * 4u);
  const double limit = solver.parameters().speed_limit;
  for (int frame = 0; frame < 10; ++frame) {
    solver.advance_frame();
    expect_sane(solver, scene.domain, limit, 3.0, "frame " + std::to_string(frame));
    expect_no_repairs(solver, "frame " + std::to_string(frame));
  }
  // It collapses: the top has come down.
  float top = 0;
  for (const float y : solver.y()) top = std::max(top, y);
  EXPECT_LT(top, 0.395f);
}

TEST(HardCases, ColumnWithoutPressureBreaksTheDensityBound) {
  // The check above sees the physics: the same column with its stiffness 1e-6 of the derived one
  // (and a speed limit that does not hide it) piles up far above the 3 rho0 it asserts.
  auto scene = box_scene({{0, 0, 0}, {0.3f, 0.45f, 0.3f}}, 0.01f);
  scene.blocks.push_back({{{0.13f, 0, 0.13f}, {0.17f, 0.4f, 0.17f}}, {}});
  scene.physics.speed_of_sound = 0.028f;
  scene.time_stepping.speed_limit = 100.0f;
  scene.time_stepping.max_time_step = 1e-3f;
  Solver solver(scene);
  double worst = 0;
  for (int frame = 0; frame < 10; ++frame) {
    solver.advance_frame();
    worst = std::max(worst, solver.last_frame_stats().max_density_ratio);
  }
  EXPECT_GT(worst, 3.0);
}

}  // namespace
}  // namespace fluidcast::sph
