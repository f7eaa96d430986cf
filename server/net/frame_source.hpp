#pragma once
/// The interface between whatever produces frames (the live SPH solver, a replay, the synthetic
/// test source) and the streaming side. The FrameLoop drives a source on the simulation thread.

#include <cstdint>
#include <optional>
#include <string>

#include "protocol/buffer.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::net {

/// What the subscribers asked for, so that a source encodes only the variants someone needs.
struct FrameRequest {
  /// Sequence number to stamp on the frame (the FrameLoop counts; it never goes back).
  std::uint64_t sequence = 0;
  /// Also encode a variant with per-particle speed (some client sent Extras::Speed).
  bool with_speed = false;
};

/// One simulation output, encoded once into shared immutable buffers.
struct EncodedFrame {
  /// The wire sequence: the frame loop's for a simulation, the recorded one for a replay (which
  /// goes back when the replay loops or seeks back).
  std::uint64_t sequence = 0;
  /// The frame loop's count of frames it published (set by FrameLoop, from 1): strictly
  /// increasing whatever the source does, so a subscriber can tell a frame it has from a new one.
  std::uint64_t stream_index = 0;
  double sim_time = 0;
  /// The frame without extras; never null for a produced frame.
  SharedBuffer plain;
  /// The frame with Extras::Speed, or null when nobody asked for it.
  SharedBuffer with_speed;
  /// Wall time spent encoding (both variants), seconds.
  double encode_seconds = 0;
  /// The buffer a subscriber that wants (or not) speed receives.
  [[nodiscard]] const SharedBuffer& variant(bool want_speed) const {
    return want_speed && with_speed ? with_speed : plain;
  }
};

/// Cumulative counters of a simulating source's solver; rates are differences of two snapshots.
struct SolverCounters {
  /// "wcsph" or "dfsph".
  std::string solver;
  std::uint64_t frames = 0, substeps = 0;
  /// DFSPH: iterations of the density and divergence solves, solves stopped at the iteration
  /// limit above their target.
  std::uint64_t density_iterations = 0, divergence_iterations = 0, unconverged_solves = 0;
  /// DFSPH's implicit viscosity: conjugate-gradient iterations (0 when explicit or off).
  std::uint64_t viscosity_iterations = 0;
  /// DFSPH's step controller (dfsph.step_error_control): substeps it shortened.
  std::uint64_t error_limited_steps = 0;
  /// Both solvers' repairs: speeds cut to the limit, NaN / infinite particles, bouncing-box clamps.
  std::uint64_t speed_limited = 0, non_finite = 0, positions_clamped = 0;
  /// Sum over frames of the frame's mean max(rho / rho0 - 1, 0).
  double compression_sum = 0;
  /// The solver's thread count now; adaptive: of at most `max_threads`, with the last
  /// comparison ("1 thread 1.2 ms a step, 2 threads 3.4 ms a step") and the switches so far.
  int threads = 0, max_threads = 0;
  bool threads_adaptive = false;
  std::string thread_comparison;
  std::uint64_t thread_switches = 0;
};

/// Produces the frames of one scene. Called from the simulation thread only.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The scene as clients see it (sent in Welcome).
  [[nodiscard]] virtual SceneInfoData scene_info() const = 0;
  /// Advances by one frame interval (1 / frame_rate simulated seconds) and encodes the result.
  [[nodiscard]] virtual EncodedFrame next_frame(const FrameRequest& request) = 0;
  /// The state before the first step, encoded (sim time 0), for sources whose first frame takes
  /// long to compute (a simulation): clients see the fluid at once instead of an empty box.
  /// Nothing for sources whose next_frame is immediate.
  [[nodiscard]] virtual std::optional<EncodedFrame> initial_frame(const FrameRequest& /*request*/) {
    return std::nullopt;
  }
  /// Simulated time of the last produced frame (0 before the first).
  [[nodiscard]] virtual double sim_time() const = 0;
  /// Back to the initial state; the next frame is the first one again (sequence continues).
  virtual void reset() = 0;
  /// Jumps to a simulated time (replays); false when the source cannot seek.
  virtual bool seek(double /*sim_time*/) { return false; }
  /// True when the source has nothing more to give (end of a replay).
  [[nodiscard]] virtual bool finished() const { return false; }
  /// The solver's counters, for sources that simulate; safe to call from any thread.
  [[nodiscard]] virtual std::optional<SolverCounters> solver_counters() const { return std::nullopt; }
};

}  // namespace fluidcast::net
