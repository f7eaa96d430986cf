#pragma once
/// Control requests from clients (pause, resume, step, reset, seek, speed) and their results, passed
/// from a session to whatever drives the frame source (the FrameLoop).

#include <cstdint>
#include <functional>
#include <string>

#include "fluidcast/fluidcast_generated.h"

namespace fluidcast::net {

/// One client's Control message as plain data.
struct ControlRequest {
  wire::ControlAction action = wire::ControlAction::Pause;
  double seek_time = 0;
  std::uint32_t request_id = 0;
  /// SetSpeed's factor.
  double speed = 0;
};

/// What became of a ControlRequest once it was applied on the simulation thread.
struct ControlResult {
  bool accepted = true;
  /// Why it was refused (empty when accepted); sent to the client in an Error.
  std::string error;
  /// Simulated time after the action.
  double sim_time = 0;
  bool paused = false;
  /// Pacing speed after the action.
  double speed = 1;
};

/// Called with each result, possibly on another thread.
using ControlDone = std::function<void(const ControlResult&)>;
/// Applies a request asynchronously and calls `done` once with the result.
using ControlHandler = std::function<void(const ControlRequest&, ControlDone done)>;

}  // namespace fluidcast::net
