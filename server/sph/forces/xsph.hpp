#pragma once
/// Monaghan 1989's XSPH: each particle's velocity drawn towards its neighbours' mean,
/// c_i = eps sum_j V / rho^_ij (v_j - v_i) W_ij (cubic spline, rho^_ij the pair's mean relative
/// density, antisymmetric so momentum is kept). A velocity correction, not a force: the DFSPH
/// step adds it to the velocity.

#include "sph/fluid_parameters.hpp"
#include "sph/forces/pair_view.hpp"
#include "sph/kernels.hpp"
#include "sph/particle_set.hpp"

namespace fluidcast::sph::forces {

/// The XSPH correction.
class Xsph {
 public:
  explicit Xsph(const FluidParameters& parameters);
  /// Writes c_i into particles.xsph_x, xsph_y, xsph_z (sized by the caller).
  void correct(const PairView& pairs, ParticleSet& particles) const;

 private:
  Kernels kernels_;
  float factor_;  ///< eps V
};

}  // namespace fluidcast::sph::forces
