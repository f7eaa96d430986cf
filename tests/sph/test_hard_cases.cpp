// Hard cases: each must stay finite, inside the domain, with bounded speed and density. The
// cases that must be stable also assert that no guard acted (the solver's counters); the
// violent ones assert what the solver did about them (steps cut, speeds limited, all counted).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "sph/bouncing_box.hpp"
#include "sph/kernels.hpp"
#include "sph/solver.hpp"
#include "sph_test_scenes.hpp"

namespace fluidcast::sph {
namespace {

using testing::box_scene;
using testing::expect_no_repairs;
using testing::expect_sane;
using testing::on_a_wall;
using testing::particles_at_speed_limit;

constexpr double kUnbounded = std::numeric_limits<double>::infinity();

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
  std::size_t seen_at_limit = 0;
  for (int frame = 0; frame < 30; ++frame) {
    solver.advance_frame();
    // No speed bound: the limit cuts every speed to itself. What must hold is that each cut the
    // state shows (a particle at the limit after the frame's last step) is in the frame's count.
    expect_sane(solver, kUnbounded, density_bound(solver), "frame " + std::to_string(frame));
    const std::size_t at_limit = particles_at_speed_limit(solver);
    EXPECT_GE(solver.last_frame_stats().repairs.speed_limited, at_limit) << "frame " << frame;
    seen_at_limit += at_limit;
  }
  // Violent: coincident particles have no pressure gradient between them but huge ones with the
  // rest; the blast is cut to the speed limit, and counted (the cuts happen within the frames,
  // where TheSpeedLimitCountsExactlyTheSpeedsItCuts sees them step by step). No particle becomes
  // NaN.
  std::printf("coincident: %zu particles seen at the limit after a frame, %llu cuts counted\n", seen_at_limit,
              static_cast<unsigned long long>(solver.totals().repairs.speed_limited));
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
    std::size_t on_walls_after_first_frame = 0;
    for (int frame = 0; frame < 30; ++frame) {
      solver.advance_frame();
      expect_sane(solver, limit, density_bound(solver), "frame " + std::to_string(frame));
      EXPECT_EQ(particles_at_speed_limit(solver), 0u) << "frame " << frame << ": a speed was cut";
      if (frame == 0) {
        std::size_t on_walls = 0;
        for (std::size_t i = 0; i < solver.size(); ++i) on_walls += on_a_wall(solver, i) ? 1 : 0;
        on_walls_after_first_frame = on_walls;
      }
    }
    // Half the particles start on walls moving out of them (the corners, and the x = 1 line at
    // 2 m/s): the box caught them, and it still holds some (those resting on the floor).
    EXPECT_GT(on_walls_after_first_frame, 0u);
    const auto& repairs = solver.totals().repairs;
    EXPECT_EQ(repairs.speed_limited, 0u);
    EXPECT_EQ(repairs.non_finite, 0u);
    // With the bouncing box the box is the wall and its contacts (seen above: particles on the
    // walls) are not repairs: Solver::substep drops the count by policy, so the zero below says
    // only that the policy holds, not that no wall was reached. With wall particles, these few
    // scattered particles are below rest density, so WCSPH's wall pushes them with no pressure and
    // the bouncing box behind the wall holds them on the floor: counted (about 16,600 clamps in
    // 30 frames, docs/STABILITY.md), not hidden.
    if (model == scene::BoundaryModel::BouncingBox)
      EXPECT_EQ(repairs.positions_clamped, 0u) << "the bouncing box's contacts are the wall model, not repairs";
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
    expect_sane(solver, p.speed_limit, 2.0, "frame " + std::to_string(frame));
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
    expect_sane(solver, 100.0 * (1 + 1e-5) + 9.81 * solver.time(), 2.0,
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
  EXPECT_EQ(solver.last_frame_stats().substeps, 0) << "no frame advanced yet";
  std::size_t seen_at_limit = 0;
  for (int frame = 0; frame < 10; ++frame) {
    solver.advance_frame();
    // No speed bound (the limit cuts every speed to itself): every cut the state shows is counted.
    expect_sane(solver, kUnbounded, density_bound(solver), "frame " + std::to_string(frame));
    const std::size_t at_limit = particles_at_speed_limit(solver);
    EXPECT_GE(solver.last_frame_stats().repairs.speed_limited, at_limit) << "frame " << frame;
    seen_at_limit += at_limit;
    // The step never collapses: the stability floor bounds the substeps per frame.
    EXPECT_LE(solver.last_frame_stats().substeps,
              static_cast<int>(1.0 / 60.0 / (0.4 * l / (2 * solver.parameters().speed_of_sound))) + 2);
  }
  // Violent: the clump's pressure throws particles beyond the speed limit, which cuts them (they
  // are seen at it), and says so; none becomes NaN.
  EXPECT_GT(seen_at_limit, 0u) << "no particle was ever seen at the speed limit";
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
    expect_sane(solver, 9.81 * solver.time() + 1e-3, 2.0, "frame " + std::to_string(frame));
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
    expect_sane(solver, limit, 3.0, "frame " + std::to_string(frame));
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

// The speed limit's counter counts the cuts, step by step: after each WCSPH step, the particles
// the state shows at the limit (off the walls) were cut in that step, and the cuts counted are
// those plus at most the particles the box moved onto a wall (which rescales their speed).
TEST(HardCases, TheSpeedLimitCountsExactlyTheSpeedsItCuts) {
  auto scene = box_scene(kUnitBox, 0.05f);
  for (int i = 0; i < 50; ++i) scene.particles.push_back({{0.5f, 0.5f, 0.5f}, {}});
  for (int i = 0; i < 20; ++i) scene.particles.push_back({{0.5f, 0.52f, 0.5f}, {}});
  Solver solver(scene);
  std::uint64_t before = solver.totals().repairs.speed_limited;
  std::size_t seen = 0;
  for (int step = 0; step < 400; ++step) {
    solver.advance_substep(1.0 / 60.0);
    const std::uint64_t cut = solver.totals().repairs.speed_limited - before;
    before = solver.totals().repairs.speed_limited;
    const std::size_t at_limit = particles_at_speed_limit(solver);
    std::size_t on_walls = 0;
    for (std::size_t i = 0; i < solver.size(); ++i) on_walls += on_a_wall(solver, i) ? 1 : 0;
    ASSERT_GE(cut, at_limit) << "step " << step << ": speeds at the limit that were not counted";
    ASSERT_LE(cut, at_limit + on_walls) << "step " << step << ": cuts counted that the state does not show";
    seen += at_limit;
  }
  EXPECT_GT(seen, 0u) << "the case must cut speeds";
}

// The bouncing box, which keeps every particle of both solvers inside the domain (so no solver
// test can see a particle outside it): what it does to one particle.
TEST(BouncingBox, PutsAParticleBeyondAWallBackOnItAndReflectsItsNormalVelocity) {
  const Box3f box{{0, 0, 0}, {1, 2, 3}};
  float x[3] = {-0.1f, 2.5f, 1.0f};
  float v[3] = {-2.0f, 4.0f, 1.0f};
  EXPECT_TRUE(bounce_into_box(x, v, box, 0.5f, 0.8f));
  EXPECT_EQ(x[0], 0.0f);
  EXPECT_EQ(x[1], 2.0f);
  EXPECT_EQ(x[2], 1.0f);
  EXPECT_FLOAT_EQ(v[0], 1.0f);    // -restitution * v, into the box
  EXPECT_FLOAT_EQ(v[1], -2.0f);
  EXPECT_FLOAT_EQ(v[2], 0.8f);    // tangential, times (1 - friction)
  // Inside, it does nothing.
  float y[3] = {0.5f, 1.0f, 1.5f};
  float w[3] = {3.0f, -3.0f, 3.0f};
  EXPECT_FALSE(bounce_into_box(y, w, box, 0.5f, 0.8f));
  EXPECT_EQ(y[0], 0.5f);
  EXPECT_EQ(w[1], -3.0f);
  // On a wall already moving inwards, the velocity is kept; NaN lands on the lower wall, stopped.
  float z[3] = {1.0f, std::nanf(""), 3.5f};
  float u[3] = {-1.0f, std::nanf(""), 1.0f};
  EXPECT_TRUE(bounce_into_box(z, u, box, 0.5f, 1.0f));
  EXPECT_EQ(z[0], 1.0f);
  EXPECT_EQ(u[0], -1.0f);
  EXPECT_EQ(z[1], 0.0f);
  EXPECT_EQ(u[1], 0.0f);
  EXPECT_EQ(z[2], 3.0f);
  EXPECT_FLOAT_EQ(u[2], -0.5f);
}

}  // namespace
}  // namespace fluidcast::sph
