#pragma once
/// Where the render loop gets its frames: each iteration it asks for the latest frame if there
/// is a new one. The synthetic source, and the stream client at integration, implement it.

#include <optional>

#include "protocol/buffer.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::render {

/// A frame handed to the renderer: the scene it belongs to and its verified message bytes.
struct FrameInput {
  SceneInfoData scene;
  /// Keeps the bytes `frame` points into alive.
  SharedBuffer bytes;
  const wire::Frame* frame = nullptr;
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
  /// Asks the frame's producer to pause, resume, step, reset or seek (a server that allows
  /// control). False when this source has no producer to ask.
  virtual bool control(wire::ControlAction /*action*/, double /*seek_time*/ = 0) { return false; }
};

}  // namespace fluidcast::render
