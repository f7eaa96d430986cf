#pragma once
/// The server's periodic stats: rates computed from two snapshots of the FrameLoop and
/// StreamServer counters, written as one spdlog line and optionally as a JSON line.

#include <chrono>
#include <fstream>
#include <memory>
#include <string>

#include "net/frame_loop.hpp"
#include "net/frame_source.hpp"
#include "net/stream_server.hpp"

namespace fluidcast::net {

/// Rates over one stats interval.
struct StatsInterval {
  double wall_seconds = 0;
  double sim_time = 0;
  /// Frames simulated (advance_frame() calls) per wall second; the JSON key "steps_per_second"
  /// predates the name, the text line says "frames simulated/s".
  double steps_per_second = 0;
  /// Simulated seconds per wall second (1 = keeps real time; below 1 = falling behind).
  double real_time_factor = 0;
  double frames_out_per_second = 0;
  double megabytes_per_second = 0;
  double encode_ms_per_frame = 0;
  std::size_t clients = 0;
  std::uint64_t drops = 0;
  std::uint64_t drops_total = 0;
  bool paused = false;
  /// The solver's figures over the interval (empty solver: the source does not simulate).
  std::string solver;
  double steps_per_frame = 0;
  /// Mean iterations per solve (DFSPH), the mean per-frame density error (percent), solves that
  /// stopped at the iteration limit above target.
  double density_iterations = 0, divergence_iterations = 0, density_error_percent = 0;
  double viscosity_iterations = 0;
  std::uint64_t unconverged_solves = 0, unconverged_total = 0;
  /// DFSPH's step controller: substeps it shortened over the interval.
  std::uint64_t error_limited_steps = 0;
  /// Repairs over the interval (both solvers): speeds cut to the limit, NaN / infinite particles,
  /// bouncing-box clamps; and since the start.
  std::uint64_t speed_limited = 0, non_finite = 0, positions_clamped = 0;
  std::uint64_t speed_limited_total = 0, non_finite_total = 0, positions_clamped_total = 0;
  /// The solver's threads now (of at most max_threads when adaptive) and the last comparison.
  int threads = 0, max_threads = 0;
  bool threads_adaptive = false;
  std::string thread_comparison;
};

/// Samples the counters and reports each interval.
class ServerStats {
 public:
  /// `json_path` empty: no JSON lines. Throws std::runtime_error naming the file when it cannot
  /// be opened for appending.
  ServerStats(const FrameLoop& loop, const StreamServer& server, const std::string& json_path,
              const FrameSource* source = nullptr);

  /// Rates since the previous call (or construction).
  [[nodiscard]] StatsInterval sample();
  /// Samples, logs one line and appends one JSON line.
  void report();

  /// "frames simulated/s 60.0, real-time x1.00, frames out/s 120.0, clients 2, 1.9 MB/s, drops 0".
  [[nodiscard]] static std::string format_line(const StatsInterval& s);
  [[nodiscard]] static std::string to_json_line(const StatsInterval& s);

 private:
  const FrameLoop& loop_;
  const StreamServer& server_;
  std::unique_ptr<std::ofstream> json_;
  std::string json_path_;
  std::chrono::steady_clock::time_point last_time_;
  FrameLoopCounters last_loop_;
  StreamServerCounters last_server_;
  const FrameSource* source_;
  SolverCounters last_solver_;
  bool warned_unconverged_ = false, warned_speed_ = false, warned_non_finite_ = false, warned_clamps_ = false;
};

}  // namespace fluidcast::net
