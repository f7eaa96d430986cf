// The force pass against a direct evaluation of the same sums over every pair (O(N^2)): the
// force pass takes its neighbours from the density pass's candidate masks, so a candidate
// dropped, doubled or mapped to the wrong particle shows up here. The cloud is dense (hundreds of
// candidates per particle: many mask words) and has particles exactly on cell faces.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sph/solver.hpp"
#include "sph_test_scenes.hpp"

namespace fluidcast::sph {
namespace {

struct Reference {
  double ax = 0, ay = 0, az = 0, cx = 0, cy = 0, cz = 0;
  /// Sum of the magnitudes of the pair terms: the scale of the rounding error.
  double scale = 0, xsph_scale = 0;
  int neighbours = 0;
};

Reference direct_sums(const ParticleSet& p, const FluidParameters& parameters, const Kernels& kernels,
                      std::size_t i) {
  const double h = parameters.support_radius, h2 = h * h;
  const double gradient_norm = kernels.spiky_gradient_norm() * parameters.pressure_gradient_correction;
  const double eta2 = 0.01 * parameters.smoothing_length * parameters.smoothing_length;
  const double viscosity = parameters.viscosity_alpha * parameters.speed_of_sound * parameters.smoothing_length;
  const double xsph_factor = parameters.xsph_epsilon * parameters.particle_mass * kernels.poly6_norm();
  Reference out;
  for (std::size_t j = 0; j < p.size(); ++j) {
    const double dx = double(p.x[i]) - p.x[j], dy = double(p.y[i]) - p.y[j], dz = double(p.z[i]) - p.z[j];
    const double r2 = dx * dx + dy * dy + dz * dz;
    // The solver decides "inside" in single precision; so does the reference.
    const float r2f = [&] {
      const float fx = p.x[i] - p.x[j], fy = p.y[i] - p.y[j], fz = p.z[i] - p.z[j];
      return fx * fx + fy * fy + fz * fz;
    }();
    if (!(r2f > 0.0f && r2f < static_cast<float>(h2))) continue;
    ++out.neighbours;
    const double r = std::sqrt(r2);
    const double dvx = double(p.vx[i]) - p.vx[j], dvy = double(p.vy[i]) - p.vy[j], dvz = double(p.vz[i]) - p.vz[j];
    const double rho_sum = double(p.density[i]) + p.density[j];
    double s = double(p.pressure_term[i]) + p.pressure_term[j];
    const double v_dot_x = dvx * dx + dvy * dy + dvz * dz;
    if (v_dot_x < 0) s -= viscosity * 2.0 * v_dot_x / ((r2 + eta2) * rho_sum);
    const double f = parameters.particle_mass * s * gradient_norm * (h - r) * (h - r) / r;
    out.ax -= f * dx;
    out.ay -= f * dy;
    out.az -= f * dz;
    out.scale += std::abs(f) * r;
    const double d = h2 - r2;
    const double w = xsph_factor * d * d * d * 2.0 / rho_sum;
    out.cx -= w * dvx;
    out.cy -= w * dvy;
    out.cz -= w * dvz;
    out.xsph_scale += std::abs(w) * std::sqrt(dvx * dvx + dvy * dvy + dvz * dvz);
  }
  return out;
}

TEST(WcsphStep, ForcesEqualDirectPairSumsOnADenseCloud) {
  const float dx = 0.01f;  // support 0.02 m: cells of 0.02 m
  auto scene = testing::box_scene({{0, 0, 0}, {0.12f, 0.12f, 0.12f}}, dx);
  scene.blocks.push_back({{{0, 0, 0}, {0.12f, 0.12f, 0.12f}}, {}});
  scene.physics.viscosity = 0.3f;
  scene.physics.xsph = 0.5f;
  scene.physics.gravity = {0, 0, 0};
  Solver solver(scene, 1);
  auto& p = solver.particles();
  const std::size_t n = p.size();
  ASSERT_GT(n, 1500u);
  // Four times the lattice density in a smaller box, a third of the particles on cell faces
  // (multiples of 0.02 m in one coordinate), random velocities.
  std::mt19937 random(7);
  std::uniform_real_distribution<float> position(0.01f, 0.09f), velocity(-1.0f, 1.0f);
  std::uniform_int_distribution<int> face(1, 4);
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] = position(random);
    p.y[i] = position(random);
    p.z[i] = position(random);
    if (i % 3 == 0) p.y[i] = 0.02f * static_cast<float>(face(random));
    p.vx[i] = velocity(random);
    p.vy[i] = velocity(random);
    p.vz[i] = velocity(random);
  }
  p.x[1] = p.x[0];  // two particles at exactly the same point: no force between them
  p.y[1] = p.y[0];
  p.z[1] = p.z[0];
  auto& step = solver.step();
  step.sort_by_cell(p, solver.grid());
  step.compute_density(p, solver.grid());
  step.compute_forces(p, solver.grid());

  int max_neighbours = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Reference ref = direct_sums(p, solver.parameters(), step.kernels(), i);
    max_neighbours = std::max(max_neighbours, ref.neighbours);
    const double tolerance = 1e-5 * ref.scale + 1e-6;
    ASSERT_NEAR(p.ax[i], ref.ax, tolerance) << "particle " << i << " with " << ref.neighbours << " neighbours";
    ASSERT_NEAR(p.ay[i], ref.ay, tolerance) << "particle " << i;
    ASSERT_NEAR(p.az[i], ref.az, tolerance) << "particle " << i;
    const double xsph_tolerance = 1e-5 * ref.xsph_scale + 1e-7;
    ASSERT_NEAR(p.xsph_x[i], ref.cx, xsph_tolerance) << "particle " << i;
    ASSERT_NEAR(p.xsph_y[i], ref.cy, xsph_tolerance) << "particle " << i;
    ASSERT_NEAR(p.xsph_z[i], ref.cz, xsph_tolerance) << "particle " << i;
  }
  // The cloud really is dense: far more candidates than one 64-bit mask word holds.
  EXPECT_GT(max_neighbours, 64);
}

}  // namespace
}  // namespace fluidcast::sph
