// The non-pressure force units (server/sph/forces/): which units a scene's settings make, and the
// property every pair force must have: antisymmetric pair terms, so the forces conserve momentum.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <random>
#include <string_view>
#include <vector>

#include "sph/fluid_parameters.hpp"
#include "sph/forces/adhesion.hpp"
#include "sph/forces/non_pressure_forces.hpp"
#include "sph/forces/surface_tension.hpp"
#include "sph/forces/viscosity.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_pairs.hpp"
#include "sph/wcsph_step.hpp"

namespace fluidcast::sph {
namespace {

using Names = std::vector<std::string_view>;

FluidParameters parameters() {
  FluidParameters p;
  p.domain = {{0, 0, 0}, {0.2f, 0.2f, 0.2f}};
  p.particle_spacing = 0.02f;
  p.support_radius = 0.04f;
  p.smoothing_length = 0.02f;
  p.particle_mass = FluidParameters::lattice_particle_mass_cubic(1000.0f, 0.02f, 0.04f);
  return p;
}

TEST(Forces, TheSetHoldsTheUnitsTheSettingsAskFor) {
  FluidParameters p = parameters();
  p.viscosity_alpha = 0.0f;
  EXPECT_EQ(forces::NonPressureForces(p, true).names(), Names{});
  p.kinematic_viscosity = 1e-6f;
  p.surface_tension = 1.0f;
  p.adhesion = 30.0f;
  p.xsph_epsilon = 0.1f;
  EXPECT_EQ(forces::NonPressureForces(p, true).names(), (Names{"viscosity", "surface tension", "adhesion", "xsph"}));
  // Adhesion needs boundary particles; WCSPH keeps its viscosity and XSPH in its own pass.
  EXPECT_EQ(forces::NonPressureForces(p, false).names(), (Names{"viscosity", "surface tension", "xsph"}));
  EXPECT_EQ(forces::NonPressureForces(p, true, forces::ForceSelection::without_viscosity_and_xsph).names(),
            (Names{"surface tension", "adhesion"}));
  // The implicit viscosity replaces the explicit one's nu; Monaghan's alpha stays explicit.
  p.implicit_viscosity = true;
  p.viscosity_alpha = 0.01f;
  EXPECT_EQ(forces::NonPressureForces(p, true).names(),
            (Names{"viscosity", "surface tension", "adhesion", "xsph", "implicit viscosity"}));
}

TEST(Forces, TheExplicitViscositysStepLimitIsMorrisOnTheCorrectedNu) {
  FluidParameters p = parameters();
  p.kinematic_viscosity = 0.01f;
  const float correction = forces::lattice_viscosity_correction(p.particle_spacing, Kernels(p.support_radius),
                                                                p.particle_mass / p.rest_density);
  EXPECT_GT(correction, 1.2f);  // the lattice sum gains 0.65 of the exact response at h = 2 dx
  EXPECT_NEAR(forces::Viscosity(p, true).max_time_step(), 0.125 * 0.02 * 0.02 / (correction * 0.01), 1e-9);
  EXPECT_TRUE(std::isinf(forces::Viscosity(p, false).max_time_step()));
}

/// A jittered 8^3 block with random velocities, its neighbour lists built.
struct Cloud {
  explicit Cloud(const FluidParameters& p) : grid(p.domain, p.support_radius), pairs(p.support_radius, p.particle_mass / p.rest_density, p.particle_mass, nullptr) {
    std::mt19937 random(7);
    std::uniform_real_distribution<float> jitter(-0.2f, 0.2f), speed(-1.0f, 1.0f);
    for (int k = 0; k < 8; ++k)
      for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) {
          particles.x.push_back(0.03f + 0.02f * (static_cast<float>(i) + jitter(random)));
          particles.y.push_back(0.03f + 0.02f * (static_cast<float>(j) + jitter(random)));
          particles.z.push_back(0.03f + 0.02f * (static_cast<float>(k) + jitter(random)));
          particles.vx.push_back(speed(random));
          particles.vy.push_back(speed(random));
          particles.vz.push_back(speed(random));
        }
    const std::size_t n = particles.x.size();
    particles.id.resize(n);
    for (auto* a : {&particles.density, &particles.pressure, &particles.pressure_term, &particles.ax, &particles.ay,
                    &particles.az})
      a->assign(n, 0.0f);
    WcsphStep(p, nullptr).sort_by_cell(particles, grid);
    pairs.build(particles, grid, false);
  }
  /// |sum_i a_i| against sum_i |a_i| after `force` alone.
  std::pair<double, double> momentum(forces::Force& force) {
    std::fill(particles.ax.begin(), particles.ax.end(), 0.0f);
    std::fill(particles.ay.begin(), particles.ay.end(), 0.0f);
    std::fill(particles.az.begin(), particles.az.end(), 0.0f);
    force.accumulate(pairs.view(), particles);
    double sx = 0, sy = 0, sz = 0, magnitude = 0;
    for (std::size_t i = 0; i < particles.x.size(); ++i) {
      sx += particles.ax[i];
      sy += particles.ay[i];
      sz += particles.az[i];
      magnitude += std::sqrt(double(particles.ax[i]) * particles.ax[i] + double(particles.ay[i]) * particles.ay[i] +
                             double(particles.az[i]) * particles.az[i]);
    }
    return {std::sqrt(sx * sx + sy * sy + sz * sz), magnitude};
  }
  ParticleSet particles;
  NeighbourGrid grid;
  NeighbourPairs pairs;
};

TEST(Forces, ViscosityAndSurfaceTensionConserveMomentum) {
  FluidParameters p = parameters();
  p.kinematic_viscosity = 1e-3f;
  p.viscosity_alpha = 0.05f;
  p.speed_of_sound = 10.0f;
  p.surface_tension = 1.0f;
  Cloud cloud(p);
  forces::Viscosity viscosity(p, true);
  forces::SurfaceTension tension(p);
  for (forces::Force* force : {static_cast<forces::Force*>(&viscosity), static_cast<forces::Force*>(&tension)}) {
    const auto [net, total] = cloud.momentum(*force);
    std::printf("%s: |sum a| %.3g against sum |a| %.3g\n", std::string(force->name()).c_str(), net, total);
    EXPECT_GT(total, 1.0) << force->name();  // it acts
    EXPECT_LT(net, 1e-5 * total) << force->name();
  }
}

}  // namespace
}  // namespace fluidcast::sph
