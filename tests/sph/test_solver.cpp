// Solver behaviour: momentum conservation, thread determinism, frame timing, reset, the API.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "sph/solver.hpp"
#include "sph_test_scenes.hpp"

namespace fluidcast::sph {
namespace {

using testing::box_scene;


// Without gravity and walls (a domain far larger than the fluid), the symmetric pressure and
// viscosity forces conserve total momentum. A compressed, randomly moving block makes the
// forces large; the drift makes the total momentum non-zero.
TEST(Solver, MomentumConservedWithoutGravityAndWalls) {
  auto scene = box_scene({{-1, -1, -1}, {1, 1, 1}}, 0.02f);
  scene.support_factor = 2.0f;
  scene.physics.gravity = {0, 0, 0};
  scene.physics.viscosity = 0.1f;
  scene.physics.speed_of_sound = 20.0f;
  // The safety clamp on |v| is not momentum conserving; keep it out of reach.
  scene.time_stepping.speed_limit = 1000.0f;
  testing::add_moving_block(scene, 0.019f);
  Solver solver(scene, 1);
  const auto p0 = testing::total_momentum(solver);
  const double norm = std::sqrt(p0[0] * p0[0] + p0[1] * p0[1] + p0[2] * p0[2]);
  ASSERT_GT(norm, 0.0);
  double max_pressure = 0;
  for (const float p : solver.pressures()) max_pressure = std::max<double>(max_pressure, p);
  ASSERT_GT(max_pressure, 1000.0) << "the block should start compressed";
  for (int step = 0; step < 1000; ++step) solver.advance_substep(1e-4);
  const auto p1 = testing::total_momentum(solver);
  const double drift = std::sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) +
                                 (p1[2] - p0[2]) * (p1[2] - p0[2]));
  EXPECT_LE(drift / norm, 1e-6);
  // The block really moved and expanded.
  EXPECT_GT(solver.time(), 0.01);
  double spread = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) spread = std::max<double>(spread, std::abs(solver.y()[i] - 0.0665));
  EXPECT_GT(spread, 0.08);
}

// 10 x 20 x 6 = 1200 particles: above the size where the loops go parallel.
scene::Scene small_dam_break() {
  auto scene = box_scene({{0, 0, 0}, {0.4f, 0.3f, 0.06f}}, 0.01f);
  scene.blocks.push_back({{{0, 0, 0}, {0.1f, 0.2f, 0.06f}}, {}});
  scene.physics.xsph = 0.1f;
  return scene;
}

// 5 x 10 x 5 particles at a coarser spacing, for the API tests.
scene::Scene tiny_dam_break() {
  auto scene = box_scene({{0, 0, 0}, {0.4f, 0.3f, 0.1f}}, 0.02f);
  scene.blocks.push_back({{{0, 0, 0}, {0.1f, 0.2f, 0.1f}}, {}});
  return scene;
}

TEST(Solver, BitIdenticalForOneAndTwoThreads) {
  const auto scene = small_dam_break();
  Solver one(scene, 1), two(scene, 2);
  for (int step = 0; step < 200; ++step) {
    one.advance_substep(1.0);
    two.advance_substep(1.0);
  }
  ASSERT_EQ(one.size(), two.size());
  ASSERT_GT(one.size(), 1000u);
  EXPECT_EQ(one.time(), two.time());
  const auto same = [](std::span<const float> a, std::span<const float> b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size_bytes()) == 0;
  };
  EXPECT_TRUE(same(one.x(), two.x()));
  EXPECT_TRUE(same(one.y(), two.y()));
  EXPECT_TRUE(same(one.z(), two.z()));
  EXPECT_TRUE(same(one.vx(), two.vx()));
  EXPECT_TRUE(same(one.vy(), two.vy()));
  EXPECT_TRUE(same(one.vz(), two.vz()));
  EXPECT_TRUE(same(one.densities(), two.densities()));
  EXPECT_TRUE(std::equal(one.ids().begin(), one.ids().end(), two.ids().begin()));
  // The fluid moved: the comparison is not of an idle state.
  double max_speed = 0;
  for (const float v : one.vx()) max_speed = std::max<double>(max_speed, std::abs(v));
  EXPECT_GT(max_speed, 0.1);
}

TEST(Solver, FramesEndExactlyOnTheOutputInterval) {
  auto scene = tiny_dam_break();
  scene.frame_rate = 50.0f;
  Solver solver(scene);
  for (int frame = 1; frame <= 3; ++frame) {
    solver.advance_frame();
    EXPECT_DOUBLE_EQ(solver.time(), frame / 50.0);
    const auto& stats = solver.last_frame_stats();
    EXPECT_GT(stats.substeps, 1);
    EXPECT_LE(stats.min_dt, stats.max_dt);
    // CFL: dt <= lambda h / c.
    EXPECT_LE(stats.max_dt, solver.parameters().cfl_number * solver.parameters().smoothing_length /
                                solver.parameters().speed_of_sound * (1 + 1e-9));
    EXPECT_GT(stats.max_density_ratio, 0.9);
    EXPECT_LT(stats.max_density_ratio, 1.2);
  }
}

TEST(Solver, ResetRestoresTheInitialState) {
  const auto scene = tiny_dam_break();
  Solver solver(scene, 2);
  const std::vector<float> y0(solver.y().begin(), solver.y().end());
  const std::vector<std::uint32_t> id0(solver.ids().begin(), solver.ids().end());
  solver.advance_frame();
  solver.advance_frame();
  ASSERT_GT(solver.time(), 0.0);
  solver.reset();
  EXPECT_EQ(solver.time(), 0.0);
  EXPECT_EQ(std::vector<float>(solver.y().begin(), solver.y().end()), y0);
  EXPECT_EQ(std::vector<std::uint32_t>(solver.ids().begin(), solver.ids().end()), id0);
}

TEST(Solver, IdsArePermutationAndTrackParticles) {
  auto scene = box_scene({{0, 0, 0}, {1, 1, 1}}, 0.05f);
  scene.physics.gravity = {0, 0, 0};
  scene.particles.push_back({{0.9f, 0.5f, 0.5f}, {0, 0, 0}});
  scene.particles.push_back({{0.1f, 0.5f, 0.5f}, {1.0f, 0, 0}});
  Solver solver(scene);
  solver.advance_frame();
  ASSERT_EQ(solver.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    if (solver.ids()[i] == 1) {
      EXPECT_NEAR(solver.x()[i], 0.1 + 1.0 / 60.0, 1e-5);
    } else {
      EXPECT_FLOAT_EQ(solver.x()[i], 0.9f);
    }
  }
  std::vector<float> speeds(2);
  solver.speeds(speeds);
  EXPECT_FLOAT_EQ(speeds[0] + speeds[1], 1.0f);
}

TEST(Solver, DerivesSpeedOfSoundAndLatticeMass) {
  auto scene = small_dam_break();
  Solver solver(scene);
  // 10 x sqrt(2 g H) with H = the top of the column.
  const double expected_c = 10.0 * std::sqrt(2.0 * 9.81 * 0.195);
  ASSERT_EQ(scene.blocks[0].box.max.y, 0.2f);
  EXPECT_NEAR(solver.parameters().speed_of_sound, expected_c, 1e-3 * expected_c);
  // Interior particles of the initial lattice have rho0.
  double interior = 0;
  int count = 0;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    if (solver.x()[i] > 0.03f && solver.x()[i] < 0.07f && solver.y()[i] > 0.05f && solver.y()[i] < 0.15f &&
        solver.z()[i] > 0.02f && solver.z()[i] < 0.04f) {
      interior += solver.densities()[i];
      ++count;
    }
  }
  ASSERT_GT(count, 0);
  EXPECT_NEAR(interior / count, 1000.0, 1e-3);
}

TEST(Solver, BoundaryParticlesOnlyWhenAsked) {
  auto scene = small_dam_break();
  EXPECT_EQ(Solver(scene).boundary_size(), 0u);
  scene.boundary.model = scene::BoundaryModel::BoundaryParticles;
  Solver with_walls(scene);
  EXPECT_GT(with_walls.boundary_size(), 1000u);
  // A wall particle sees the boundary: its density is close to rho0, not the ~0.8 rho0 of a
  // particle at a free surface.
  for (std::size_t i = 0; i < with_walls.size(); ++i) {
    if (with_walls.y()[i] < 0.01f && with_walls.x()[i] > 0.03f && with_walls.x()[i] < 0.07f &&
        with_walls.z()[i] > 0.02f && with_walls.z()[i] < 0.04f) {
      EXPECT_NEAR(with_walls.densities()[i], 1000.0, 5.0);
    }
  }
}

}  // namespace
}  // namespace fluidcast::sph

namespace fluidcast::sph {
namespace {

// On the initial lattice, the (renormalised) symmetric pressure force of a hydrostatic pressure
// field p = rho0 g (H - y) balances gravity exactly for interior particles.
TEST(WcsphStep, HydrostaticPressureBalancesGravityOnTheLattice) {
  auto scene = testing::box_scene({{0, 0, 0}, {0.16f, 0.16f, 0.16f}}, 0.01f);
  scene.blocks.push_back({{{0, 0, 0}, {0.16f, 0.16f, 0.16f}}, {}});
  scene.physics.viscosity = 0.0f;
  Solver solver(scene, 1);
  auto& particles = solver.particles();
  const double rho0 = solver.parameters().rest_density, g = 9.81, top = 0.16;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    particles.density[i] = static_cast<float>(rho0);
    particles.pressure[i] = static_cast<float>(rho0 * g * (top - particles.y[i]));
    particles.pressure_term[i] = static_cast<float>(particles.pressure[i] / (rho0 * rho0));
  }
  solver.step().compute_forces(particles, solver.grid());
  const double h = solver.parameters().support_radius;
  int interior = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const auto away = [&](float c) { return c > h && c < 0.16 - h; };
    if (!away(particles.x[i]) || !away(particles.y[i]) || !away(particles.z[i])) continue;
    ++interior;
    EXPECT_NEAR(particles.ay[i], 0.0, 0.01 * g) << "particle at y = " << particles.y[i];
    EXPECT_NEAR(particles.ax[i], 0.0, 1e-3 * g);
  }
  EXPECT_GT(interior, 100);
}

}  // namespace
}  // namespace fluidcast::sph
