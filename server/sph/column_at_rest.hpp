#pragma once
/// A column at rest against the hydrostatic closed form p(y) = rho0 g (H - y), shared by the
/// accuracy tests, the scene benchmark (--resting-column) and the report. The observables were
/// fixed before any run (tests/data/reference/README.md): after 0.5 s of settling (30 frames at 60
/// frames/s), on every frame to 1.0 s the column's height (top particle + dx / 2) against H and the
/// mean |rho / rho0 - 1| below one support radius of the top; and the least-squares slope of the
/// Shepard-interpolated pressure against height, in rho0 g, as a time mean over the substeps of
/// every 15-frame window (sampled once a frame, DFSPH's substep sawtooth aliases).

#include "sph/repairs.hpp"
#include "scene/scene.hpp"
#include "sph/solver.hpp"

namespace fluidcast::sph {

inline constexpr int kColumnSettleFrames = 30, kColumnEndFrames = 60, kColumnSlopeWindow = 15;

struct ColumnRun {
  double worst_height = 0;                   ///< largest |height / H - 1| over the frames
  double worst_density = 0;                  ///< largest mean |rho / rho0 - 1| below one support of the top
  double worst_slope = 0;                    ///< largest |window mean slope - 1|
  double min_slope = 1e9, max_slope = -1e9;  ///< window means
  int frames = 0, windows = 0;
  /// Frames with fewer than 100 particles below the top's support, or fewer than 20 in the
  /// slope's interior: the column is too small for its observables (0 for a real column).
  int thin_frames = 0;
  /// Wall seconds the observables took (inside the frames: the slope at every substep), for a
  /// benchmark to take out of the solver's cost.
  double measuring_seconds = 0;
  Repairs settling_repairs;  ///< what the guards repaired before the gates apply
  Repairs repairs;           ///< ... and after, while they apply
  /// DFSPH: the solver's density iterations and substeps after the first frame (which builds the
  /// hydrostatic pressure from zero), for the iterations per step after it.
  std::uint64_t first_frame_density_iterations = 0, first_frame_steps = 0;
};

/// The dam break's column (its one block) held at rest by walls on all four sides, at
/// `per_width` particles across its width (the block's width over the scene's spacing: the
/// shipped resolution); everything else as the scene has it.
[[nodiscard]] scene::Scene column_at_rest(const scene::Scene& dam_break, int per_width);

/// Runs `solver`, a column `width` wide and `height` tall at the domain's low corner, through
/// the observables above (kColumnEndFrames frames from its current state). The pressure is
/// interpolated with the solver's own kernel (DFSPH the cubic spline, WCSPH poly6).
[[nodiscard]] ColumnRun run_column_at_rest(Solver& solver, double width, double height);

}  // namespace fluidcast::sph
