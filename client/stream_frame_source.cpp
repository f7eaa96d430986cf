#include "stream_frame_source.hpp"

#include <charconv>
#include <stdexcept>

#include <fmt/format.h>

namespace fluidcast::client {

void parse_endpoint(const std::string& text, std::string& host, std::uint16_t& port) {
  std::string port_text;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos) throw std::invalid_argument("'" + text + "': missing ']'");
    host = text.substr(1, close - 1);
    if (close + 1 < text.size()) {
      if (text[close + 1] != ':') throw std::invalid_argument("'" + text + "': expected ':' after ']'");
      port_text = text.substr(close + 2);
    }
  } else {
    const auto colon = text.rfind(':');
    if (colon != std::string::npos && text.find(':') != colon)
      throw std::invalid_argument("'" + text + "': write IPv6 addresses as [ADDR]:PORT");
    host = colon == std::string::npos ? text : text.substr(0, colon);
    if (colon != std::string::npos) port_text = text.substr(colon + 1);
  }
  if (host.empty()) throw std::invalid_argument("'" + text + "': no host");
  port = kDefaultPort;
  if (!port_text.empty()) {
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), value);
    if (ec != std::errc{} || end != port_text.data() + port_text.size() || value == 0 || value > 65535)
      throw std::invalid_argument("'" + text + "': port must be 1..65535");
    port = static_cast<std::uint16_t>(value);
  }
}

StreamFrameSource::StreamFrameSource(ClientOptions options, bool exit_when_gone)
    : endpoint_(fmt::format("{}:{}", options.host, options.port)),
      exit_when_gone_(exit_when_gone),
      client_(std::move(options)) {
  client_.start();
}

StreamFrameSource::~StreamFrameSource() { client_.stop(); }

std::optional<render::FrameInput> StreamFrameSource::poll() {
  auto received = client_.latest_frame();
  if (!received) return std::nullopt;
  auto scene = client_.scene_info();
  if (!scene) return std::nullopt;
  render::FrameInput input;
  input.scene = std::move(*scene);
  input.frame = received->frame();
  input.bytes = std::move(received->buffer);
  input.index = received->index;
  return input;
}

bool StreamFrameSource::alive() const {
  const ClientState state = client_.state();
  if (state == ClientState::rejected || state == ClientState::stopped) return false;
  if (exit_when_gone_ && state == ClientState::server_gone && client_.bye_reason()) return false;
  return true;
}

std::uint32_t StreamFrameSource::control(wire::ControlAction action, double value) {
  const auto scene = client_.scene_info();
  if (!scene || !scene->control_allowed || client_.state() != ClientState::streaming) return 0;
  return client_.send_control(action, value);
}

render::SourceReport StreamFrameSource::report() const {
  render::SourceReport r;
  r.status = status();
  r.address = endpoint_;
  r.connected = client_.state() == ClientState::streaming;
  const ClientStats stats = client_.stats();
  r.frames_received = stats.frames_received;
  r.frames_dropped = stats.sequence_gaps;
  r.frames_skipped = stats.frames_skipped;
  r.frames_with_repairs = stats.frames_with_repairs;
  r.latency_ms = stats.latency_last_ms;
  r.control_replies = stats.control_acks;
  r.control_refusals = stats.control_refusals;
  if (const auto ack = client_.last_control_ack())
    r.last_reply = *ack;
  if (r.control_refusals > 0)
    if (const auto error = client_.last_server_error(); error && error->code == wire::ErrorCode::ControlRefused)
      r.last_refusal = error->message;
  return r;
}

std::string StreamFrameSource::status() const {
  const ClientState state = client_.state();
  switch (state) {
    case ClientState::streaming: return "streaming from " + endpoint_;
    case ClientState::connecting: return "connecting to " + endpoint_;
    case ClientState::server_gone: return "waiting for server " + endpoint_;
    case ClientState::rejected: {
      // The server's Error when it sent one; else why the connection failed (a TLS handshake).
      const auto error = client_.last_server_error();
      if (error) return "rejected by " + endpoint_ + ": " + error->message;
      return client_.last_disconnect_reason();
    }
    default: return state_name(state);
  }
}

}  // namespace fluidcast::client
