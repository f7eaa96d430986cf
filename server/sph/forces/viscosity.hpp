#pragma once
/// Explicit viscosity on the fluid pairs, two models in one pair sum:
/// - the fluid's own kinematic viscosity nu after Morris, Fox & Zhu 1997 / Monaghan 2005
///   (SPlisHSPlasH's "standard" viscosity): a_i = 2 (d + 2) nu sum_j V / rho^_ij
///   (v_ij . x_ij) / (r^2 + 0.01 h^2) grad W_ij, rho^_ij the pair's mean relative density, scaled
///   so that the lattice's shear response is exact (lattice_viscosity_correction);
/// - Monaghan 1992's artificial viscosity alpha c h on approaching pairs only (c the scene's
///   reference speed of sound, h the smoothing length): the solvers' one numerical dissipation,
///   equivalent to a kinematic viscosity alpha c h / 10 that vanishes as h does.
/// With the implicit viscosity (ImplicitViscosity) the first is left to that solve.

#include "sph/fluid_parameters.hpp"
#include "sph/forces/force.hpp"
#include "sph/kernels.hpp"

namespace fluidcast::sph::forces {

/// The factor that makes 2 (d + 2) sum_j V ((v_i - v_j) . x_ij) / (r^2 + eta^2) grad W_ij give
/// exactly nu d2v_x/dy2 for the shear v_x = a y^2 on the lattice of `spacing` (cubic spline,
/// support h): it gains 0.65 of the exact 2 nu a at h = 2 dx without it.
float lattice_viscosity_correction(float spacing, const Kernels& kernels, float volume);

/// The explicit viscosity (laminar and artificial).
class Viscosity final : public Force {
 public:
  /// `laminar` false leaves nu to the implicit solve (only the artificial part acts).
  Viscosity(const FluidParameters& parameters, bool laminar);
  [[nodiscard]] std::string_view name() const override { return "viscosity"; }
  void accumulate(const PairView& pairs, ParticleSet& particles) override;
  /// 0.125 h^2 / nu (Morris et al. 1997) for nu and for the artificial part's alpha c h / 10.
  [[nodiscard]] double max_time_step() const override;
  /// Whether either part acts (a scene without viscosity needs no pair sum).
  [[nodiscard]] bool active() const { return laminar_ > 0.0f || artificial_ > 0.0f; }

 private:
  float smoothing_length_, eta2_;
  /// 2 (d + 2) nu times the lattice correction (0 when not laminar), and alpha c h.
  float laminar_, artificial_;
  /// nu times the lattice correction, and alpha c h / 10 (the step limits).
  double laminar_nu_, artificial_nu_;
};

}  // namespace fluidcast::sph::forces
