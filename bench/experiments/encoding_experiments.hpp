#pragma once
/// Experiment 7 of docs/REPORT.md: f32 against q16 frames on the wire (encode_frame +
/// decode_particles on real solver frames) and none / lz4 / zstd recordings of them.

#include "result_table.hpp"
#include "sph_experiments.hpp"

namespace fluidcast::bench {

/// 7. Bytes per frame against position error, for wire encodings and recording compressions.
[[nodiscard]] ResultTable run_encoding(const ExperimentOptions& options);

}  // namespace fluidcast::bench
