#pragma once
/// The client side of a fluidcast stream, shared by the viewer and the headless client:
/// connects (IPv4 or IPv6, optional token), handshakes, runs its I/O on its own thread, hands
/// the newest frame to the render loop through a mailbox that never blocks, counts frames,
/// sequence gaps and latency, and reconnects with backoff when the server goes away.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "net/frame_mailbox.hpp"
#include "protocol/messages.hpp"
#include "protocol/protocol.hpp"
#include "transport/tls_context.hpp"

namespace fluidcast::client {

/// Where a StreamClient stands, for a viewer to show.
enum class ClientState {
  idle,         ///< not started
  connecting,   ///< resolving, connecting or waiting for Welcome
  streaming,    ///< Welcome received, frames arrive
  server_gone,  ///< the connection ended (Bye, error, reset); reconnecting if enabled
  rejected,     ///< the server refused us for good (bad token, protocol version)
  stopped       ///< stop() was called
};

/// A readable name for a state ("streaming", "server gone", ...).
[[nodiscard]] const char* state_name(ClientState state);

/// When and how often to reconnect.
struct ReconnectPolicy {
  bool enabled = true;
  std::chrono::milliseconds initial_delay{200};
  std::chrono::milliseconds max_delay{5000};
  double factor = 2.0;
};

/// Settings of a StreamClient.
struct ClientOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = kDefaultPort;
  std::string token;
  std::string client_name = "fluidcast-client";
  /// wire::Extras bit flags.
  std::uint32_t want_extras = 0;
  std::size_t max_message_bytes = kMaxServerMessageBytes;
  ReconnectPolicy reconnect;
  /// Time for connecting, and again for the Welcome.
  std::chrono::milliseconds connect_timeout{3000};
  /// Latency samples kept for stats().recent_latency_ms.
  std::size_t latency_samples = 1024;
  /// 0: the render loop gets the newest frame (the mailbox; frames it was too slow for are
  /// skipped). K >= 1: it gets every K-th frame received, counting from the first (index 0, K,
  /// 2K, ...), in order, none skipped while fewer than `pick_queue_frames` wait (the headless
  /// client's --every: a run starts at the first frame it received, whatever its draw rate).
  std::uint32_t pick_every = 0;
  std::size_t pick_queue_frames = 512;
  /// TLS on every connection when enabled: the server's certificate is verified against
  /// tls.ca_file (or the system store) and must carry `host`.
  transport::TlsClientConfig tls;
};

using fluidcast::ControlAckData;

/// An Error message the server sent.
struct ServerError {
  wire::ErrorCode code = wire::ErrorCode::None;
  std::string message;
};

/// Counters since start().
struct ClientStats {
  std::uint64_t frames_received = 0;
  /// Frames missing between consecutive received sequence numbers (dropped by the server).
  std::uint64_t sequence_gaps = 0;
  /// Frames received but replaced by a newer one before the render loop took one (this client
  /// draws slower than frames arrive): skipped here, apart from the server's drops. With
  /// pick_every, picked frames dropped from a full queue (the oldest first).
  std::uint64_t frames_skipped = 0;
  std::uint64_t bytes_received = 0;
  /// Successful handshakes (1 + reconnections).
  std::uint64_t connections = 0;
  std::uint64_t last_sequence = 0;
  /// Receive time minus the frame's send time, milliseconds.
  double latency_last_ms = 0;
  double latency_mean_ms = 0;
  double latency_max_ms = 0;
  /// The most recent latencies, oldest first.
  std::vector<double> recent_latency_ms;
  /// Frames the server marked with solver repairs (speed cuts, NaN, wall clamps, unconverged
  /// solves; the first is logged as a warning).
  std::uint64_t frames_with_repairs = 0;
  /// ControlAcks received, and Errors refusing a control (ControlRefused).
  std::uint64_t control_acks = 0;
  std::uint64_t control_refusals = 0;
  /// The current connection's transport: "plain TCP", or "TLSv1.3, TLS_AES_128_GCM_SHA256".
  std::string transport;
};

/// One stream from one server. All methods are thread-safe.
class StreamClient {
 public:
  /// Throws std::runtime_error naming the flag and file when a TLS file cannot be loaded.
  explicit StreamClient(ClientOptions options);
  ~StreamClient();
  StreamClient(const StreamClient&) = delete;
  StreamClient& operator=(const StreamClient&) = delete;

  /// Starts the I/O thread and the first connection attempt.
  void start();
  /// Says Bye if connected, closes and joins the I/O thread (idempotent).
  void stop();

  [[nodiscard]] ClientState state() const;
  /// Waits (up to `timeout`) until the client is in `state`; true if it got there.
  bool wait_for_state(ClientState state, std::chrono::milliseconds timeout) const;
  /// The scene of the current (or last) connection, once Welcome arrived.
  [[nodiscard]] std::optional<SceneInfoData> scene_info() const;
  /// The newest frame not returned before (with pick_every: the oldest picked frame not returned
  /// before), or nothing. Never blocks.
  [[nodiscard]] std::optional<ReceivedFrame> latest_frame();
  /// Called on the I/O thread with every frame received (verified, before the mailbox that
  /// keeps only the newest) and the connection's scene; for a recording tap that must see them
  /// all. An empty function removes it; the call returns once no tap call is running.
  using FrameTap = std::function<void(const ReceivedFrame&, const SceneInfoData&)>;
  void set_frame_tap(FrameTap tap);
  [[nodiscard]] ClientStats stats() const;
  /// Sends a Control message (when streaming); returns its request id. `value`: the target
  /// time of a Seek, the factor of a SetSpeed (ignored by the other actions).
  std::uint32_t send_control(wire::ControlAction action, double value = 0);
  /// The newest ControlAck received, if any.
  [[nodiscard]] std::optional<ControlAckData> last_control_ack() const;
  /// Waits for the ControlAck of `request_id`.
  [[nodiscard]] std::optional<ControlAckData> wait_for_control_ack(
      std::uint32_t request_id, std::chrono::milliseconds timeout) const;
  /// The last Error the server sent, if any.
  [[nodiscard]] std::optional<ServerError> last_server_error() const;
  /// Why the last connection ended or failed (empty while none did).
  [[nodiscard]] std::string last_disconnect_reason() const;
  /// The server's Bye reason, if it said Bye.
  [[nodiscard]] std::optional<std::string> bye_reason() const;

 private:
  class Connection;
  void set_state(ClientState state);

  ClientOptions options_;
  std::shared_ptr<asio::ssl::context> tls_context_;
  FrameMailbox mailbox_;
  /// pick_every's frames, oldest first, and those dropped from the front when full (mutex_).
  std::deque<ReceivedFrame> picked_;
  std::uint64_t picked_dropped_ = 0;
  std::mutex tap_mutex_;
  FrameTap tap_;
  std::unique_ptr<Connection> connection_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  ClientState state_ = ClientState::idle;
  std::optional<SceneInfoData> scene_;
  ClientStats stats_;
  double latency_sum_ms_ = 0;
  std::size_t latency_next_ = 0;
  std::deque<ControlAckData> acks_;
  std::optional<ServerError> server_error_;
  std::string disconnect_reason_;
  std::optional<std::string> bye_reason_;
  std::uint32_t next_request_id_ = 1;
};

}  // namespace fluidcast::client
