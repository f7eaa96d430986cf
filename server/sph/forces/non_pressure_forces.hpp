#pragma once
/// The non-pressure forces one scene has, built once from its parameters: the explicit forces
/// (viscosity, surface tension, adhesion) behind the Force interface, the XSPH correction and the
/// implicit viscosity solve. A predictor-corrector pressure solver (DFSPH) calls `apply` once per
/// substep before its pressure solves and never needs to know which of them a scene uses; a
/// scene without a force pays nothing for it.

#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "sph/fluid_parameters.hpp"
#include "sph/forces/force.hpp"
#include "sph/forces/implicit_viscosity.hpp"
#include "sph/forces/xsph.hpp"
#include "sph/solve_result.hpp"

namespace fluidcast::sph::forces {

/// Which of a scene's forces a solver takes from this set.
enum class ForceSelection {
  /// Every force the scene has (DFSPH).
  all,
  /// All but the viscosity and XSPH, which WCSPH sums within its own pressure pass (the spiky
  /// gradient, vectorised) and which are the same pair terms as the units' (Monaghan, Morris et al.).
  without_viscosity_and_xsph,
};

/// A scene's non-pressure forces.
class NonPressureForces {
 public:
  /// `boundary_particles`: whether the solver's view carries boundary neighbours (adhesion needs them).
  NonPressureForces(const FluidParameters& parameters, bool boundary_particles,
                    ForceSelection selection = ForceSelection::all);

  /// a = gravity + every explicit force at the current state; v += dt a, plus the XSPH
  /// correction; then the implicit viscosity's solve (its result in viscosity_result()).
  void apply(const PairView& pairs, ParticleSet& particles, float dt);
  /// Adds every explicit force at the current state to particles.ax, ay, az (for a solver that
  /// integrates itself; no gravity, no XSPH, no implicit solve).
  void accumulate(const PairView& pairs, ParticleSet& particles);
  /// The implicit viscosity's solve of the last `apply` (zero iterations when there is none).
  [[nodiscard]] const SolveResult& viscosity_result() const { return viscosity_result_; }
  /// The smallest step limit of the explicit forces (infinity when none sets one).
  [[nodiscard]] double max_time_step() const;
  /// The explicit forces in the order they are summed, then "xsph" and "implicit viscosity" when present.
  [[nodiscard]] std::vector<std::string_view> names() const;
  /// Bytes of the forces' own data.
  [[nodiscard]] std::size_t bytes() const;

 private:
  Vec3f gravity_;
  std::vector<std::unique_ptr<Force>> forces_;
  std::optional<Xsph> xsph_;
  std::optional<ImplicitViscosity> implicit_viscosity_;
  SolveResult viscosity_result_;
};

}  // namespace fluidcast::sph::forces
