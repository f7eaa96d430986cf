#pragma once
/// Test support: a hand-driven TCP peer that sends whatever bytes a test wants (hostile ones
/// included) and reads what the server answers, with timeouts on every wait.

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "protocol/message_parser.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::testing {

/// A blocking loopback TCP connection with timed reads.
class RawPeer {
 public:
  /// Connects to 127.0.0.1:port; `receive_buffer` > 0 sets SO_RCVBUF before connecting.
  explicit RawPeer(std::uint16_t port, int receive_buffer = 0);
  ~RawPeer();
  RawPeer(const RawPeer&) = delete;
  RawPeer& operator=(const RawPeer&) = delete;

  /// Sends all bytes; false when the connection refused them.
  bool send(std::span<const std::uint8_t> bytes);
  bool send(const SharedBuffer& message) { return send(message->bytes()); }
  /// Our side's port: the server names this session "127.0.0.1:<port>".
  [[nodiscard]] std::uint16_t local_port() const;
  /// Half-closes: no more bytes from us.
  void shutdown_send();

  /// The next message from the server, or nothing when none came within `timeout` or the
  /// connection ended.
  std::optional<std::vector<std::uint8_t>> read_message(std::chrono::milliseconds timeout);
  /// Reads until an Error arrives (skipping other messages); its code and text.
  std::optional<std::pair<wire::ErrorCode, std::string>> read_error(std::chrono::milliseconds timeout);
  /// Reads and discards until the server closes the connection; true if it did in time.
  bool wait_closed(std::chrono::milliseconds timeout);

 private:
  // -1: closed or error, 0: timeout, else bytes read.
  long read_some(std::chrono::milliseconds timeout);

  int fd_ = -1;
  MessageParser parser_{ParserLimits{kMaxServerMessageBytes, 64, 100000}};
  std::vector<std::uint8_t> chunk_ = std::vector<std::uint8_t>(64 * 1024);
  bool closed_ = false;
};

}  // namespace fluidcast::testing
