#pragma once
/// Akinci, Akinci & Teschner 2013's adhesion (their eq. 8): fluid drawn towards obstacles by
/// -beta psi_b A(r) x_ib / r over the obstacles' sheet particles. Not towards the walls: their
/// two lattice layers of full mass pull about twice as hard as an Akinci sheet and press the fluid
/// through the domain's faces (measured on mucus_bunny at beta 30: 128,552 bouncing-box clamps in
/// 2 s, 8 without).

#include "sph/fluid_parameters.hpp"
#include "sph/forces/akinci_kernels.hpp"
#include "sph/forces/force.hpp"

namespace fluidcast::sph::forces {

/// The adhesion of beta = FluidParameters::adhesion; needs boundary particles in the view.
class Adhesion final : public Force {
 public:
  explicit Adhesion(const FluidParameters& parameters);
  [[nodiscard]] std::string_view name() const override { return "adhesion"; }
  void accumulate(const PairView& pairs, ParticleSet& particles) override;

 private:
  AkinciKernels kernels_;
  float beta_;
};

}  // namespace fluidcast::sph::forces
