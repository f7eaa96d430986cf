#pragma once
/// Where the render loop gets its frames: each iteration it asks for the latest frame if there
/// is a new one. The synthetic source, and the stream client at integration, implement it.

#include <cstdint>
#include <optional>
#include <string>

#include "protocol/buffer.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::render {

/// A frame handed to the renderer: the scene it belongs to and its verified message bytes.
struct FrameInput {
  SceneInfoData scene;
  /// Keeps the bytes `frame` points into alive.
  SharedBuffer bytes;
  const wire::Frame* frame = nullptr;
  /// The frame's place in what the source has: among the frames a stream client received, counting
  /// from the first (0); a recording's frame number; a synthetic frame's number. A client that
  /// keeps every K-th frame (the headless --every) picks by it.
  std::uint64_t index = 0;
};

/// A producer's answer to a control request (protocol/messages.hpp).
using ControlReply = ControlAckData;

/// What a source can say about itself for a status display. Counters are cumulative: a reader
/// sees what changed by comparing two reports.
struct SourceReport {
  /// One line: "streaming from 127.0.0.1:7878", "synthetic", "rejected by ...: bad token".
  std::string status;
  /// The server's address ("" for local sources).
  std::string address;
  /// Frames can come (streaming, or a local source).
  bool connected = true;
  std::uint64_t frames_received = 0;
  /// Frames the server dropped for us (gaps in the sequence numbers).
  std::uint64_t frames_dropped = 0;
  /// Frames that came but were never drawn: a newer one replaced them before the render loop
  /// was ready (a paced local replay: frames past due that it jumped over).
  std::uint64_t frames_skipped = 0;
  /// Frames the server marked with solver repairs.
  std::uint64_t frames_with_repairs = 0;
  /// Frames of a recording that could not be read back (damaged chunks) and were skipped.
  std::uint64_t frames_unreadable = 0;
  /// Send-to-receive latency of the newest frame, milliseconds (0: not measured).
  double latency_ms = 0;
  /// Control answers so far, the newest of them, and refusals (ControlRefused errors).
  std::uint64_t control_replies = 0;
  std::optional<ControlReply> last_reply;
  std::uint64_t control_refusals = 0;
  std::string last_refusal;
};

/// The render loop's input.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The latest frame when there is a new one since the last call, else nullopt.
  [[nodiscard]] virtual std::optional<FrameInput> poll() = 0;
  /// False once no more frames will come (the source is finished or broken).
  [[nodiscard]] virtual bool alive() const = 0;
  /// A line for the status display ("synthetic", "connected to ...", "waiting for server").
  [[nodiscard]] virtual std::string status() const = 0;
  /// Counters and control answers for the status display.
  [[nodiscard]] virtual SourceReport report() const {
    SourceReport r;
    r.status = status();
    return r;
  }
  /// Asks the frame's producer to pause, resume, step, reset, seek (`value`: the time) or change
  /// its speed (`value`: the factor), when it is a server that allows control. Returns the
  /// request's id, which its ControlReply carries, or 0 when there is no producer to ask.
  virtual std::uint32_t control(wire::ControlAction /*action*/, double /*value*/ = 0) { return 0; }
};

}  // namespace fluidcast::render
