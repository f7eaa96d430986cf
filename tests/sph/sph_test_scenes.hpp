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

/// Asserts the invariants of the hard cases: finite state, every particle inside the domain,
/// |v| <= max_speed, rho / rho0 <= max_density_ratio.
inline void expect_sane(const Solver& solver, const Box3f& domain, double max_speed,
                        double max_density_ratio, const std::string& what) {
  const double rho0 = solver.parameters().rest_density;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    const float x = solver.x()[i], y = solver.y()[i], z = solver.z()[i];
    ASSERT_TRUE(std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) << what << " particle " << i;
    ASSERT_TRUE(x >= domain.min.x && x <= domain.max.x && y >= domain.min.y && y <= domain.max.y &&
                z >= domain.min.z && z <= domain.max.z)
        << what << " particle " << i << " at (" << x << ", " << y << ", " << z << ")";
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
  EXPECT_EQ(s.repairs.non_finite, 0u) << what << ": NaN or infinite particles";
  EXPECT_EQ(s.repairs.positions_clamped, 0u) << what << ": positions put back into the domain";
  EXPECT_EQ(s.unconverged_solves, 0) << what << ": unconverged solves";
}

}  // namespace fluidcast::sph::testing
