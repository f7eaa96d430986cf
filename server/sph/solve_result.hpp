#pragma once
/// What one iterative solve did (the pressure solves, the implicit viscosity).

namespace fluidcast::sph {

/// What one solve did.
struct SolveResult {
  int iterations = 0;
  /// The error the last iteration reached (the pressure solves: a mean fraction, or compression
  /// over one step for the divergence; the viscosity: |r| / |b|).
  double error = 0;
  /// False when the iteration limit stopped it above its target.
  bool converged = true;
};

}  // namespace fluidcast::sph
