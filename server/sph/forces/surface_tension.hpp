#pragma once
/// Akinci, Akinci & Teschner 2013's surface tension: per pair a cohesion -gamma m C(r) x_ij / r and
/// a curvature term -gamma (n_i - n_j), both scaled by K_ij = 2 rho0 / (rho_i + rho_j), which
/// strengthens them where the surface lacks neighbours (their eq. 7); antisymmetric, so momentum
/// is kept. The normals n_i = h sum_j V / rho^_j grad W_ij are large and outward at the surface and
/// zero inside; they are computed from the step's stored gradients before the pair sum.

#include <vector>

#include "sph/fluid_parameters.hpp"
#include "sph/forces/akinci_kernels.hpp"
#include "sph/forces/force.hpp"

namespace fluidcast::sph::forces {

/// The surface tension of gamma = FluidParameters::surface_tension.
class SurfaceTension final : public Force {
 public:
  explicit SurfaceTension(const FluidParameters& parameters);
  [[nodiscard]] std::string_view name() const override { return "surface tension"; }
  void accumulate(const PairView& pairs, ParticleSet& particles) override;
  /// Bytes of the normals.
  [[nodiscard]] std::size_t bytes() const override;

 private:
  void compute_normals(const PairView& pairs);
  AkinciKernels kernels_;
  float gamma_, mass_;
  std::vector<float> normal_x_, normal_y_, normal_z_;
};

}  // namespace fluidcast::sph::forces
