#pragma once
/// The numbers the WCSPH step works with, derived once from a scene: particle mass, support
/// radius, equation of state constants, time-step criteria and wall coefficients.

#include <span>

#include "protocol/messages.hpp"
#include "scene/scene.hpp"

namespace fluidcast::sph {

/// Plain settings of one simulation (SI units). Built by `from_scene`, or by hand in tests.
struct FluidParameters {
  Box3f domain;
  float particle_spacing = 0.02f;
  float support_radius = 0.04f;
  /// Length in the CFL and force criteria and Monaghan's viscosity: support radius / 2.
  float smoothing_length = 0.02f;
  float rest_density = 1000.0f;
  /// m = rho0 / sum_j W(x_ij) over an interior lattice, so a filled lattice has rho = rho0.
  float particle_mass = 0.008f;
  /// 1 / kappa with kappa = -(1/3) sum_j V_j x_ij . grad W_ij over the interior lattice: the
  /// spiky gradient rescaled so that the pressure force is exact for a linear pressure field on
  /// the initial lattice (a constant form of the Bonet & Lok 1999 gradient correction; 1.056
  /// at h = 2 dx). A constant factor keeps the force antisymmetric, so momentum is conserved.
  float pressure_gradient_correction = 1.0f;
  Vec3f gravity{0.0f, -9.81f, 0.0f};
  scene::EquationOfState equation_of_state = scene::EquationOfState::Tait;
  float tait_exponent = 7.0f;
  float speed_of_sound = 10.0f;
  /// Tait B = rho0 c^2 / gamma, or ideal-gas K.
  float stiffness = 1.0e5f;
  float viscosity_alpha = 0.0f;
  float xsph_epsilon = 0.0f;
  float cfl_number = 0.4f;
  float force_factor = 0.25f;
  /// Largest substep (s).
  float max_time_step = 1.0f / 60.0f;
  /// Safety clamp on |v| (m/s).
  float speed_limit = 10.0f;
  scene::BoundaryModel boundary_model = scene::BoundaryModel::BouncingBox;
  float restitution = 0.0f;
  /// DFSPH with wall particles: the walls' clearance in spacings (scene::Boundary), 0 off.
  float wall_clearance = 0.0f;
  float friction = 0.0f;
  float frame_rate = 60.0f;

  /// Which solver steps the fluid; DFSPH uses the cubic spline for density and gradients, so its
  /// particle mass is the cubic-spline lattice mass.
  scene::SolverKind solver = scene::SolverKind::Wcsph;
  /// DFSPH: dt = dfsph_cfl dx / v_max within [dfsph_min_time_step, dfsph_max_time_step].
  float dfsph_cfl = 0.4f;
  float dfsph_min_time_step = 1.0e-4f;
  float dfsph_max_time_step = 0.005f;
  /// DFSPH targets as fractions: mean max(rho*/rho0 - 1, 0), and the mean compression the
  /// remaining divergence causes over one step, dt max(D(rho/rho0)/Dt, 0).
  float max_density_error = 1.0e-4f;
  float max_divergence_error = 1.0e-3f;
  /// Share of the over-pressure counted in the density error (scene::DfsphSettings).
  float over_pressure_weight = 0.0f;
  int min_iterations = 2;
  int max_iterations = 100;
  bool divergence_solve = true;
  bool warm_start = true;
  /// Chebyshev acceleration's spectral radius (scene::DfsphSettings); 0: plain Jacobi.
  float chebyshev_rho = 0.0f;
  /// The density solve's first pressure from hydrostatics (scene::DfsphSettings).
  bool hydrostatic_start = false;
  /// The density solve adds the nonlinear remainder of its prediction (scene::DfsphSettings).
  bool nonlinear_prediction = false;
  /// The next step's length from the compression the last one left (scene::DfsphSettings).
  bool step_error_control = false;
  /// DFSPH's kinematic viscosity nu (m^2/s).
  float kinematic_viscosity = 0.0f;
  /// Akinci et al. 2013's gamma and beta (DFSPH).
  float surface_tension = 0.0f, adhesion = 0.0f;
  /// DFSPH: the viscosity as an implicit solve (Weiler et al. 2018).
  bool implicit_viscosity = false;

  /// Derives every number from the scene; `initial_positions` and `initial_velocities` give the
  /// fluid height and initial speeds for the default speed of sound (10 x sqrt(2 g H)).
  static FluidParameters from_scene(const scene::Scene& scene,
                                    std::span<const Vec3f> initial_positions,
                                    std::span<const Vec3f> initial_velocities);

  /// rho0 / sum of poly6 over a cubic lattice of `spacing` around one particle (itself included).
  static float lattice_particle_mass(float rest_density, float spacing, float support_radius);

  /// rho0 / sum of the cubic spline over a cubic lattice of `spacing` (itself included).
  static float lattice_particle_mass_cubic(float rest_density, float spacing, float support_radius);

  /// 1 / kappa on a cubic lattice of `spacing` (see pressure_gradient_correction).
  static float lattice_gradient_correction(float spacing, float support_radius);
};

}  // namespace fluidcast::sph
