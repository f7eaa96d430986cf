#pragma once
/// The one interface of the explicit non-pressure forces (viscosity, surface tension, adhesion):
/// each adds its acceleration at the step's neighbourhoods and states the step it allows. The
/// pressure solvers never see which forces a scene has (SPlisHSPlasH separates its non-pressure
/// forces from its pressure solvers the same way).

#include <cstddef>
#include <limits>
#include <string_view>

#include "sph/forces/pair_view.hpp"
#include "sph/particle_set.hpp"

namespace fluidcast::sph::forces {

/// One explicit non-pressure force.
class Force {
 public:
  virtual ~Force() = default;
  /// What it is, for stats and tests ("viscosity", "surface tension", "adhesion").
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// Adds the force per unit mass (m/s^2) on every fluid particle to particles.ax, ay, az, from the
  /// current positions and velocities. A per-particle gather in a fixed neighbour order: the
  /// result does not depend on the thread count.
  virtual void accumulate(const PairView& pairs, ParticleSet& particles) = 0;
  /// The largest explicit step (s) under which the force stays stable; infinity when it sets none.
  [[nodiscard]] virtual double max_time_step() const { return std::numeric_limits<double>::infinity(); }
  /// Bytes of the force's own per-particle data.
  [[nodiscard]] virtual std::size_t bytes() const { return 0; }
};

}  // namespace fluidcast::sph::forces
