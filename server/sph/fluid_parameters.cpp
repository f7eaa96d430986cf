#include "sph/fluid_parameters.hpp"

#include <algorithm>
#include <cmath>

#include "sph/kernels.hpp"

namespace fluidcast::sph {

namespace {
/// sum over the cubic lattice of `spacing` around one point (itself included) of w(r^2).
template <class Weight>
double lattice_sum(float spacing, float support_radius, Weight&& w) {
  const int n = static_cast<int>(std::ceil(support_radius / spacing));
  double sum = 0.0;
  for (int k = -n; k <= n; ++k)
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i) {
        const float dx = static_cast<float>(i) * spacing;
        const float dy = static_cast<float>(j) * spacing;
        const float dz = static_cast<float>(k) * spacing;
        sum += w(dx * dx + dy * dy + dz * dz);
      }
  return sum;
}
}  // namespace

float FluidParameters::lattice_particle_mass(float rest_density, float spacing,
                                             float support_radius) {
  const Kernels kernels(support_radius);
  const double sum = lattice_sum(spacing, support_radius, [&](float r2) { return kernels.poly6(r2); });
  return static_cast<float>(rest_density / sum);
}

float FluidParameters::lattice_particle_mass_cubic(float rest_density, float spacing,
                                                   float support_radius) {
  const Kernels kernels(support_radius);
  const double sum =
      lattice_sum(spacing, support_radius, [&](float r2) { return kernels.cubic(std::sqrt(r2)); });
  return static_cast<float>(rest_density / sum);
}

float FluidParameters::lattice_gradient_correction(float spacing, float support_radius) {
  const Kernels kernels(support_radius);
  const int n = static_cast<int>(std::ceil(support_radius / spacing));
  double weight_sum = 0.0, kappa = 0.0;
  for (int k = -n; k <= n; ++k)
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i) {
        const float dx = static_cast<float>(i) * spacing;
        const float dy = static_cast<float>(j) * spacing;
        const float dz = static_cast<float>(k) * spacing;
        const float r2 = dx * dx + dy * dy + dz * dz;
        weight_sum += kernels.poly6(r2);
        // x . grad W = factor * r^2
        kappa -= static_cast<double>(kernels.spiky_gradient_factor(std::sqrt(r2))) * r2;
      }
  // V_j = 1 / sum W (the lattice volume that gives rho0), kappa = (1/3) sum V x . grad W.
  kappa /= 3.0 * weight_sum;
  return kappa > 0 ? static_cast<float>(1.0 / kappa) : 1.0f;
}

FluidParameters FluidParameters::from_scene(const scene::Scene& scene,
                                            std::span<const Vec3f> initial_positions,
                                            std::span<const Vec3f> initial_velocities) {
  FluidParameters p;
  p.domain = scene.domain;
  p.particle_spacing = scene.particle_spacing;
  p.support_radius = scene.support_radius();
  p.smoothing_length = 0.5f * p.support_radius;
  p.rest_density = scene.physics.rest_density;
  p.particle_mass = lattice_particle_mass(p.rest_density, p.particle_spacing, p.support_radius);
  p.pressure_gradient_correction = lattice_gradient_correction(p.particle_spacing, p.support_radius);
  p.gravity = scene.physics.gravity;
  p.equation_of_state = scene.physics.equation_of_state;
  p.tait_exponent = scene.physics.tait_exponent;

  // Expected maximum speed: free fall over the fluid height along gravity, or the initial speed.
  const Vec3f g = p.gravity;
  const double g_norm = std::sqrt(double(g.x) * g.x + double(g.y) * g.y + double(g.z) * g.z);
  double expected_speed = 0.0;
  if (g_norm > 0 && !initial_positions.empty()) {
    // Height of the highest particle above the lowest domain corner, measured along -g.
    const double ux = -g.x / g_norm, uy = -g.y / g_norm, uz = -g.z / g_norm;
    const Box3f& d = scene.domain;
    const double floor_height = std::min(d.min.x * ux, d.max.x * ux) +
                                std::min(d.min.y * uy, d.max.y * uy) +
                                std::min(d.min.z * uz, d.max.z * uz);
    double top = floor_height;
    for (const auto& q : initial_positions) top = std::max(top, q.x * ux + q.y * uy + q.z * uz);
    expected_speed = std::sqrt(2.0 * g_norm * (top - floor_height));
  }
  for (const auto& v : initial_velocities)
    expected_speed = std::max(expected_speed, std::sqrt(double(v.x) * v.x + double(v.y) * v.y +
                                                        double(v.z) * v.z));
  const double derived_c = expected_speed > 0 ? 10.0 * expected_speed : 10.0;
  p.speed_of_sound = scene.physics.speed_of_sound > 0 ? scene.physics.speed_of_sound
                                                      : static_cast<float>(derived_c);
  const float c2 = p.speed_of_sound * p.speed_of_sound;
  if (p.equation_of_state == scene::EquationOfState::Tait)
    p.stiffness = p.rest_density * c2 / p.tait_exponent;
  else
    p.stiffness = scene.physics.stiffness > 0 ? scene.physics.stiffness : c2;
  p.viscosity_alpha = scene.physics.viscosity >= 0.0f ? scene.physics.viscosity
                      : scene.solver == scene::SolverKind::Dfsph ? scene::kDfsphArtificialViscosity
                                                                  : scene::kWcsphArtificialViscosity;
  p.xsph_epsilon = scene.physics.xsph;
  p.cfl_number = scene.time_stepping.cfl_number;
  p.force_factor = scene.time_stepping.force_factor;
  p.frame_rate = scene.frame_rate;
  const float frame_interval = 1.0f / scene.frame_rate;
  p.max_time_step = scene.time_stepping.max_time_step > 0
                        ? std::min(scene.time_stepping.max_time_step, frame_interval)
                        : frame_interval;
  p.speed_limit = scene.time_stepping.speed_limit > 0 ? scene.time_stepping.speed_limit
                                                      : p.speed_of_sound;
  p.boundary_model = scene.boundary.model;
  p.restitution = scene.boundary.restitution;
  p.wall_clearance = scene.boundary.model == scene::BoundaryModel::BoundaryParticles ? scene.boundary.clearance : 0.0f;
  p.friction = scene.boundary.friction;
  p.solver = scene.solver;
  if (p.solver == scene::SolverKind::Dfsph) {
    p.particle_mass = lattice_particle_mass_cubic(p.rest_density, p.particle_spacing, p.support_radius);
    p.pressure_gradient_correction = 1.0f;
  }
  const scene::DfsphSettings& d = scene.dfsph;
  p.dfsph_cfl = d.cfl_number;
  p.dfsph_min_time_step = d.min_time_step;
  p.dfsph_max_time_step = d.max_time_step > 0 ? std::min(d.max_time_step, frame_interval) : frame_interval;
  p.dfsph_min_time_step = std::min(p.dfsph_min_time_step, p.dfsph_max_time_step);
  p.max_density_error = d.max_density_error * 0.01f;
  p.max_divergence_error = d.max_divergence_error * 0.01f;
  p.over_pressure_weight = d.over_pressure_weight;
  p.min_iterations = static_cast<int>(d.min_iterations);
  p.max_iterations = static_cast<int>(d.max_iterations);
  p.divergence_solve = d.divergence_solve;
  p.warm_start = d.warm_start;
  p.chebyshev_rho = d.chebyshev_rho;
  p.hydrostatic_start = d.hydrostatic_start;
  p.nonlinear_prediction = d.nonlinear_prediction;
  p.step_error_control = d.step_error_control;
  p.kinematic_viscosity = scene.physics.kinematic_viscosity;
  p.surface_tension = scene.physics.surface_tension;
  p.adhesion = scene.physics.adhesion;
  p.implicit_viscosity = scene.physics.implicit_viscosity;
  return p;
}

}  // namespace fluidcast::sph
