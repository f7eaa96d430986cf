#pragma once
/// The simulation thread: steps a FrameSource at the scene's frame rate (paced to wall time, or
/// as fast as possible), encodes each frame once and publishes it to the Broadcaster. Applies
/// pause / resume / step / reset / seek between frames. It never waits on the network.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include "net/broadcaster.hpp"
#include "net/control.hpp"
#include "net/frame_source.hpp"

namespace fluidcast::net {

/// How frames are paced.
enum class Pacing {
  realtime,  ///< one frame per 1 / frame_rate wall seconds
  max        ///< as fast as the source can produce them
};

/// Settings of the FrameLoop.
struct FrameLoopOptions {
  Pacing pacing = Pacing::realtime;
  /// Stop (or restart, with `loop`) once this much simulated time has passed; 0 = forever.
  double duration = 0;
  /// Restart from the initial state at the end instead of finishing.
  bool loop = false;
  /// Start paused (the first frame comes with a step or resume).
  bool start_paused = false;
  /// Wall-clock pacing speed-up: 2 plays a frame every half interval (replays' --speed).
  double speed = 1.0;
  /// Hold the first step until this many clients have subscribed (they get the initial frame
  /// when they join), so that a run they record or render starts at its beginning; 0: start at once.
  std::size_t wait_for_clients = 0;
};

/// Cumulative counters of the loop; rates are differences of two snapshots.
struct FrameLoopCounters {
  std::uint64_t frames = 0;
  /// Simulated seconds advanced in total (resets do not take it back).
  double sim_advanced = 0;
  double sim_time = 0;
  double encode_seconds = 0;
  /// Wall seconds spent producing and publishing frames.
  double busy_seconds = 0;
  bool paused = false;
  bool finished = false;
};

/// Drives one FrameSource on its own thread.
class FrameLoop {
 public:
  /// The pacing speeds a SetSpeed control may ask for.
  static constexpr double kMinSpeed = 0.01;
  static constexpr double kMaxSpeed = 64;

  FrameLoop(FrameSource& source, Broadcaster& broadcaster, FrameLoopOptions options);
  ~FrameLoop();
  FrameLoop(const FrameLoop&) = delete;
  FrameLoop& operator=(const FrameLoop&) = delete;

  /// Starts the simulation thread.
  void start();
  /// Stops and joins the simulation thread (idempotent).
  void stop();
  /// Queues a control request; `done` is called on the simulation thread once it is applied.
  void control(const ControlRequest& request, ControlDone done);
  /// A ControlHandler that forwards to control(), for sessions.
  [[nodiscard]] ControlHandler control_handler();
  /// Called once (on the simulation thread) when the duration is over and `loop` is off, or
  /// when the source failed (see failure()).
  void on_finished(std::function<void()> callback);
  /// Why the source stopped the loop (its exception's message), or "" while it has not failed.
  [[nodiscard]] std::string failure() const;
  [[nodiscard]] FrameLoopCounters counters() const;

 private:
  void run();
  void produce_frame();
  /// Publishes the source's initial frame to the clients (a preview), when it has one; true if
  /// it did.
  bool publish_initial_frame();
  void apply(const ControlRequest& request, const ControlDone& done);

  FrameSource& source_;
  Broadcaster& broadcaster_;
  FrameLoopOptions options_;
  double frame_interval_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::pair<ControlRequest, ControlDone>> commands_;
  bool stop_requested_ = false;
  bool paused_ = false;
  /// Wall-clock pacing speed (options.speed, then SetSpeed controls).
  double speed_ = 1.0;
  FrameLoopCounters counters_;
  std::uint64_t next_sequence_ = 1;
  std::function<void()> on_finished_;
  std::string failure_;
  std::thread thread_;
};

}  // namespace fluidcast::net
