#pragma once
/// Experiments 1-4 of docs/REPORT.md, run through the real sph::Solver on scenes built in code
/// from the built-in scenes: time stepping, equation of state, resolution, boundary model.

#include "result_table.hpp"

namespace fluidcast::bench {

/// Sizes and threads of one experiment run.
struct ExperimentOptions {
  /// Small sizes and fewer settings (CI).
  bool quick = false;
  /// Solver threads; 0 = OpenMP default.
  int threads = 0;
};

/// 1. CFL factor 0.1..1.0 and fixed steps: dam-break front error against Martin & Moyce (1952)
///    and mean compression, against wall seconds per simulated second.
[[nodiscard]] ResultTable run_time_stepping(const ExperimentOptions& options);
/// 2. Tait at several speeds of sound against the ideal-gas law at several K: hydrostatic
///    density error against cost.
[[nodiscard]] ResultTable run_equation_of_state(const ExperimentOptions& options);
/// 3. Particles per column width (10, 20, 40): front error against cost.
[[nodiscard]] ResultTable run_resolution(const ExperimentOptions& options);
/// 4. Bouncing box against boundary particles: pressure error near the walls and column height
///    against cost.
[[nodiscard]] ResultTable run_boundary_model(const ExperimentOptions& options);

}  // namespace fluidcast::bench
