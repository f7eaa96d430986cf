#pragma once
/// Experiments 5 and 6 of docs/REPORT.md on the CPU reference (common/surface/): the
/// marching-cubes grid and the field function, each surface error against ms per frame.

#include "result_table.hpp"
#include "sph_experiments.hpp"

namespace fluidcast::bench {

/// 5. Grids 32..256: vertex distance to the exact sphere of a lone compact ball and to the
///    256^3 surface of a real solver frame, against ms per frame (lattice + extraction).
[[nodiscard]] ResultTable run_marching_cubes_grid(const ExperimentOptions& options);
/// 6. Compact against inverse square and inverse linear with cut-offs Rc/a: distance of the
///    cut surface to the uncut field's surface, against ms per frame.
[[nodiscard]] ResultTable run_field_function(const ExperimentOptions& options);

}  // namespace fluidcast::bench
