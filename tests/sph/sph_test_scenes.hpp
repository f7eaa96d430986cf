#pragma once
// Small scenes built in code for the solver tests, and the invariants every run must keep.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>

#include "scene/scene.hpp"
#include "sph/solver.hpp"

namespace fluidcast::sph::testing {

/// A closed box with gravity, bouncing walls and no fluid yet.
inline scene::Scene box_scene(const Box3f& domain, float spacing) {
  scene::Scene s;
  s.name = "test";
  s.domain = domain;
  s.particle_spacing = spacing;
  return s;
}

/// Asserts the invariants of the hard cases: finite state, |v| <= max_speed, rho / rho0 <=
/// max_density_ratio. (Not "inside the domain": both solvers end every step in the bouncing box,
/// so every particle is inside whatever the physics did. Whether the physics kept a particle in
/// is what the clamp counter says behind wall particles, expect_no_repairs; the box itself is
/// tested in test_hard_cases.cpp, BouncingBox.*. Nor a speed bound equal to the speed limit,
/// which the limit guarantees: particles_at_speed_limit() checks that its cuts are counted.)
inline void expect_sane(const Solver& solver, double max_speed, double max_density_ratio,
                        const std::string& what) {
  const double rho0 = solver.parameters().rest_density;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    const float x = solver.x()[i], y = solver.y()[i], z = solver.z()[i];
    ASSERT_TRUE(std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) << what << " particle " << i;
    const double speed = std::sqrt(double(solver.vx()[i]) * solver.vx()[i] +
                                   double(solver.vy()[i]) * solver.vy()[i] +
                                   double(solver.vz()[i]) * solver.vz()[i]);
    ASSERT_TRUE(std::isfinite(speed)) << what << " particle " << i;
    ASSERT_LE(speed, max_speed) << what << " particle " << i;
    ASSERT_TRUE(std::isfinite(solver.densities()[i]) && std::isfinite(solver.pressures()[i]))
        << what << " particle " << i;
    ASSERT_LE(solver.densities()[i] / rho0, max_density_ratio) << what << " particle " << i;
  }
}

/// Whether a particle lies on one of the domain's walls, where the bouncing box puts the particles
/// it catches (and rescales their velocity).
inline bool on_a_wall(const Solver& s, std::size_t i) {
  const Box3f& d = s.parameters().domain;
  const float x = s.x()[i], y = s.y()[i], z = s.z()[i];
  return x == d.min.x || x == d.max.x || y == d.min.y || y == d.max.y || z == d.min.z || z == d.max.z;
}

/// The particles that WCSPH's speed limit cut in the last step, as the state shows them without
/// the counters: off the walls, at the limit to float rounding (the cut scales |v| to exactly the
/// limit; a speed the physics left alone lands within 1e-6 of it by chance only).
inline std::size_t particles_at_speed_limit(const Solver& s) {
  const double limit = s.parameters().speed_limit;
  std::size_t count = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double speed = std::sqrt(double(s.vx()[i]) * s.vx()[i] + double(s.vy()[i]) * s.vy()[i] +
                                   double(s.vz()[i]) * s.vz()[i]);
    if (!on_a_wall(s, i) && std::abs(speed / limit - 1.0) <= 1e-6) ++count;
  }
  return count;
}

/// Adds an 8 x 8 x 8 block at `spacing` from the origin, moving at (1, 0, 0) m/s plus a random
/// +-0.5 m/s per component (seed 11): the momentum tests' fluid.
inline void add_moving_block(scene::Scene& scene, float spacing) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> jitter(-0.5f, 0.5f);
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i)
        scene.particles.push_back({{spacing * static_cast<float>(i), spacing * static_cast<float>(j),
                                    spacing * static_cast<float>(k)},
                                   {1.0f + jitter(rng), jitter(rng), jitter(rng)}});
}

/// Total momentum (kg m/s) of the fluid.
inline std::array<double, 3> total_momentum(const Solver& s) {
  std::array<double, 3> p{0, 0, 0};
  const double m = s.parameters().particle_mass;
  for (std::size_t i = 0; i < s.size(); ++i) {
    p[0] += m * s.vx()[i];
    p[1] += m * s.vy()[i];
    p[2] += m * s.vz()[i];
  }
  return p;
}

/// Asserts that no guard acted in the last frame: no speed cut to the limit, no NaN repaired, no
/// position put back by the bouncing box behind wall particles, no unconverged DFSPH solve.
/// With these at zero, expect_sane's bounds hold because of the physics, not a clamp.
inline void expect_no_repairs(const Solver& solver, const std::string& what) {
  const auto& s = solver.last_frame_stats();
  EXPECT_EQ(s.repairs.speed_limited, 0u) << what << ": speeds cut to the limit";
  // The state agrees: no particle sits at the limit, where a cut (counted or not) leaves it.
  EXPECT_EQ(particles_at_speed_limit(solver), 0u) << what << ": particles at the speed limit";
  EXPECT_EQ(s.repairs.non_finite, 0u) << what << ": NaN or infinite particles";
  EXPECT_EQ(s.repairs.positions_clamped, 0u) << what << ": positions put back into the domain";
  EXPECT_EQ(s.unconverged_solves, 0) << what << ": unconverged solves";
}

}  // namespace fluidcast::sph::testing
