#pragma once
/// The render loop's frame input from a live server: a StreamClient's latest-frame mailbox
/// behind render::FrameSource, so the viewer and the headless client render a stream exactly as
/// they render synthetic frames.

#include <memory>
#include <optional>
#include <string>

#include "net/stream_client.hpp"
#include "render/frame_source.hpp"

namespace fluidcast::client {

/// Frames from a fluidcast server over TCP; reconnects when the server goes away.
class StreamFrameSource final : public render::FrameSource {
 public:
  /// Starts connecting at once. `exit_when_gone`: alive() turns false once the server has said
  /// Bye or rejected us (the headless client); otherwise it keeps reconnecting (the viewer).
  StreamFrameSource(ClientOptions options, bool exit_when_gone);
  ~StreamFrameSource() override;

  [[nodiscard]] std::optional<render::FrameInput> poll() override;
  [[nodiscard]] bool alive() const override;
  [[nodiscard]] std::string status() const override;
  [[nodiscard]] render::SourceReport report() const override;
  /// Sends a Control message when the server said it allows control.
  std::uint32_t control(wire::ControlAction action, double value = 0) override;

  [[nodiscard]] StreamClient& client() { return client_; }

 private:
  std::string endpoint_;
  bool exit_when_gone_;
  StreamClient client_;
};

/// Splits "HOST:PORT" or "[V6]:PORT" (port defaults to 7878); throws std::invalid_argument
/// naming the flag's value when it is malformed.
void parse_endpoint(const std::string& text, std::string& host, std::uint16_t& port);

}  // namespace fluidcast::client
