#pragma once
/// Weiler, Koschier, Brand & Bender 2018 ("A physically consistent implicit viscosity solver for
/// SPH fluids"): the fluid's viscosity as (I - dt L) v = v*, L the explicit operator of
/// Viscosity (Morris et al. 1997's pair sum with the lattice correction). Symmetric positive
/// definite, since L is a negative semi-definite pair sum: conjugate gradients, matrix-free over
/// the step's stored gradients, from v* itself, until |r| <= 1e-4 |v*|. Stable at any step, so
/// very viscous fluids (slime) are not held to the explicit 0.125 h^2 / nu.

#include <cstddef>
#include <vector>

#include "sph/fluid_parameters.hpp"
#include "sph/forces/pair_view.hpp"
#include "sph/particle_set.hpp"
#include "sph/solve_result.hpp"

namespace fluidcast::sph::forces {

/// The implicit viscosity solve; holds its CG vectors between steps.
class ImplicitViscosity {
 public:
  explicit ImplicitViscosity(const FluidParameters& parameters);
  /// Replaces the velocities by the solution of (I - dt L) v = v (at most `max_iterations`).
  SolveResult solve(const PairView& pairs, ParticleSet& particles, float dt);
  /// Bytes of the pair weights and CG vectors.
  [[nodiscard]] std::size_t bytes() const;

 private:
  float coefficient_;  ///< 2 (d + 2) nu times the lattice correction
  float eta2_;
  int max_iterations_;
  /// The pair weights and CG vectors (x, y, z interleaved).
  std::vector<float> weight_, x_, r_, d_, q_;
  std::vector<double> block_sums_;
};

}  // namespace fluidcast::sph::forces
