#pragma once
/// One connection of the StreamServer, plain TCP or TLS (the same code over either transport):
/// handshake, a bounded frame queue that drops the oldest frame, replies that are never dropped,
/// one async_write in flight, and a timer on every wait (the TLS handshake and the Hello
/// together, the progress of each write).

#include <asio/steady_timer.hpp>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "net/broadcaster.hpp"
#include "net/control.hpp"
#include "protocol/message_parser.hpp"
#include "protocol/protocol.hpp"
#include "transport/byte_stream.hpp"

namespace fluidcast::net {

/// Settings every session of a server shares.
struct SessionOptions {
  /// Frames queued per session; when full the oldest is dropped.
  std::size_t queue_depth = 3;
  /// Time from connect to a complete Hello (the TLS handshake included).
  std::chrono::milliseconds handshake_timeout{5000};
  /// Time one write may take; a client that stops reading is disconnected after it.
  std::chrono::milliseconds write_timeout{5000};
  /// Largest message accepted from the client.
  std::size_t max_message_bytes = kMaxClientMessageBytes;
  /// Required Hello.token; empty means no authentication.
  std::string token;
  std::string server_name = "fluidcast-server";
  /// Replies waiting to be written beyond which a client is dropped as abusive.
  std::size_t max_pending_replies = 64;
};

/// Counters of one session, readable from any thread.
struct SessionCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_dropped = 0;
  std::uint64_t bytes_sent = 0;
  /// Most frames ever waiting in the queue at once (never above queue_depth).
  std::size_t max_queued_frames = 0;
};

/// One client connection. Create with make_shared, then start() or reject().
class Session final : public FrameSink, public std::enable_shared_from_this<Session> {
 public:
  /// Called once when the session has closed, on its strand.
  using ClosedCallback = std::function<void(Session&)>;

  Session(std::unique_ptr<transport::ByteStream> stream, Broadcaster& broadcaster, SessionOptions options,
          ControlHandler control, ClosedCallback on_closed);

  /// Starts the handshake (TLS first, if the stream is TLS): waits for Hello, then streams.
  void start();
  /// Answers the connection with an Error (server full, ...) and closes it (after the TLS
  /// handshake, so that the client can read it).
  void reject(wire::ErrorCode code, std::string text);
  /// Sends Bye, then closes once it is written (or the write timeout passes). Any thread.
  void shutdown(std::string reason);

  void on_frame(const EncodedFrame& frame) override;
  [[nodiscard]] bool wants_speed() const override { return wants_speed_.load(); }

  /// "address:port" of the client.
  [[nodiscard]] const std::string& peer() const { return peer_; }
  [[nodiscard]] SessionCounters counters() const;
  /// True once the Hello was accepted (the session receives frames).
  [[nodiscard]] bool streaming() const { return streaming_flag_.load(); }

 private:
  /// TLS: checks that the client speaks TLS at all, handshakes, then runs `then`; plain: runs it.
  void secure_then(std::function<void()> then);
  void sniff(std::function<void()> then);
  void read();
  void handle(const wire::Message& message);
  void handle_hello(const wire::Hello& hello);
  void handle_control(const wire::Control& control);
  void send_reply(SharedBuffer reply);
  void send_and_close(SharedBuffer last, std::string reason);
  void write_next();
  void arm_handshake_timer();
  void close(const std::string& reason);
  bool fail(const std::error_code& ec, std::string_view what);

  std::unique_ptr<transport::ByteStream> stream_;
  asio::steady_timer handshake_timer_;
  asio::steady_timer write_timer_;
  Broadcaster& broadcaster_;
  const SessionOptions options_;
  ControlHandler control_;
  ClosedCallback on_closed_;
  std::string peer_;
  std::string client_name_;
  MessageParser parser_;
  std::array<std::uint8_t, 4096> read_buffer_{};

  // Shared with the simulation thread (on_frame) under mutex_.
  mutable std::mutex mutex_;
  std::deque<SharedBuffer> frames_;
  std::deque<SharedBuffer> replies_;
  /// EncodedFrame::stream_index of the last frame queued (the latest frame handed over on
  /// subscribe may come again with the next publish).
  std::uint64_t last_stream_index_ = 0;
  bool accepting_frames_ = false;
  bool write_scheduled_ = false;
  SessionCounters counters_;

  // Strand only.
  enum class Phase { tls_handshake, awaiting_hello, streaming, closing, closed };
  Phase phase_ = Phase::awaiting_hello;
  std::string close_reason_;
  SharedBuffer in_flight_;
  std::uint64_t write_generation_ = 0;

  std::atomic<bool> wants_speed_{false};
  std::atomic<bool> streaming_flag_{false};
};

}  // namespace fluidcast::net
