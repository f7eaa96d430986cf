#pragma once
/// The counts of what the solvers' guards repaired.

#include <cstdint>

namespace fluidcast::sph {

/// What a step's guards changed that the physics did not: counted per particle and step, never
/// hidden (the stats, the wire and `--strict` report them).
struct Repairs {
  /// Speeds cut to the scene's speed limit (WCSPH).
  std::uint64_t speed_limited = 0;
  /// Particles whose velocity or position was NaN or infinite (velocity zeroed, position on a wall).
  std::uint64_t non_finite = 0;
  /// Positions the bouncing box put back into the domain.
  std::uint64_t positions_clamped = 0;
  Repairs& operator+=(const Repairs& o) {
    speed_limited += o.speed_limited;
    non_finite += o.non_finite;
    positions_clamped += o.positions_clamped;
    return *this;
  }
};

}  // namespace fluidcast::sph
