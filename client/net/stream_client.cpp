#include "net/stream_client.hpp"

#include <algorithm>
#include <asio/connect.hpp>
#include <asio/executor_work_guard.hpp>
#include <asio/io_context.hpp>
#include <asio/ip/tcp.hpp>
#include <asio/post.hpp>
#include <asio/steady_timer.hpp>
#include <asio/write.hpp>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "protocol/message_parser.hpp"
#include "transport/byte_stream.hpp"

#include <openssl/ssl.h>

namespace fluidcast::client {

const char* state_name(ClientState state) {
  switch (state) {
    case ClientState::idle: return "idle";
    case ClientState::connecting: return "connecting";
    case ClientState::streaming: return "streaming";
    case ClientState::server_gone: return "server gone";
    case ClientState::rejected: return "rejected";
    case ClientState::stopped: return "stopped";
  }
  return "unknown";
}

/// The I/O thread and everything it owns; all members below are touched on that thread only.
class StreamClient::Connection {
 public:
  explicit Connection(StreamClient& owner)
      : owner_(owner),
        work_(asio::make_work_guard(io_)),
        resolver_(io_),
        timer_(io_),
        read_buffer_(256 * 1024) {}

  void start() {
    asio::post(io_, [this] { connect(); });
    thread_ = std::thread([this] { io_.run(); });
  }

  void stop() {
    asio::post(io_, [this] {
      stopped_ = true;
      if (welcomed_ && stream_ && stream_->socket().is_open()) {
        // Best effort, never blocking: a Bye that does not fit the socket buffer is skipped.
        const auto bye = encode_bye("client stopped");
        stream_->try_write(asio::buffer(bye->bytes().data(), bye->bytes().size()));
      }
      close_socket();
      timer_.cancel();
      resolver_.cancel();
      work_.reset();
    });
    if (thread_.joinable()) thread_.join();
  }

  void send(SharedBuffer message) {
    asio::post(io_, [this, message = std::move(message)] {
      if (!welcomed_ || !stream_ || !stream_->socket().is_open()) return;
      writes_.push_back(message);
      if (writes_.size() == 1) write_next();
    });
  }

 private:
  std::string where() const { return owner_.options_.host + ":" + std::to_string(owner_.options_.port); }

  void connect() {
    if (stopped_) return;
    owner_.set_state(ClientState::connecting);
    const auto generation = ++generation_;
    timer_.expires_after(owner_.options_.connect_timeout);
    timer_.async_wait([this, generation](const std::error_code& ec) {
      if (ec || generation != generation_) return;
      lost(welcomed_ ? "timed out" : "no Welcome within the connect timeout");
    });
    resolver_.async_resolve(
        owner_.options_.host, std::to_string(owner_.options_.port),
        [this, generation](const std::error_code& ec, asio::ip::tcp::resolver::results_type results) {
          if (generation != generation_ || stopped_) return;
          if (ec) return lost("cannot resolve " + where() + ": " + ec.message());
          // The last attempt's stream stays alive one attempt longer: its cancelled operations
          // (a TLS stream's reach into the stream's own state) have long run by then.
          previous_stream_ = std::move(stream_);
          stream_ = owner_.tls_context_
                        ? transport::make_tls_stream(io_.get_executor(), owner_.tls_context_,
                                                     asio::ssl::stream_base::client, owner_.options_.host)
                        : transport::make_plain_stream(io_.get_executor());
          asio::async_connect(stream_->socket(), results,
                              [this, generation](const std::error_code& cec, const auto&) {
                                if (generation != generation_ || stopped_) return;
                                if (cec) return lost("cannot connect to " + where() + ": " + cec.message());
                                connected();
                              });
        });
  }

  void connected() {
    std::error_code ignored;
    stream_->socket().set_option(asio::ip::tcp::no_delay(true), ignored);
    if (!stream_->encrypted()) return say_hello();
    const auto generation = generation_;
    stream_->async_handshake([this, generation](const std::error_code& ec) {
      if (generation != generation_ || stopped_) return;
      if (ec) {
        std::string why = stream_->explain(ec);
        if (ERR_GET_REASON(static_cast<unsigned long>(ec.value())) == SSL_R_WRONG_VERSION_NUMBER &&
            ec.category() == asio::error::get_ssl_category())
          why += " (the server answered in plain TCP: is it started with --tls-cert and --tls-key?)";
        // A certificate that fails its checks, or a server that does not speak TLS, will do so
        // again: say so once instead of retrying forever. A handshake cut short is retried.
        if (transport::is_tls_failure(ec)) rejected_ = true;
        return lost("TLS handshake with " + where() + " failed: " + why);
      }
      spdlog::debug("{}: {}", where(), stream_->description());
      say_hello();
    });
  }

  void say_hello() {
    parser_ = std::make_unique<MessageParser>(ParserLimits{owner_.options_.max_message_bytes, 16, 64});
    last_sequence_ = 0;
    HelloData hello;
    hello.client_name = owner_.options_.client_name;
    hello.want_extras = owner_.options_.want_extras;
    hello.token = owner_.options_.token;
    writes_.clear();
    writes_.push_back(encode_hello(hello));
    write_next();
    read();
  }

  void write_next() {
    const auto generation = generation_;
    const auto bytes = writes_.front()->bytes();
    stream_->async_write(asio::buffer(bytes.data(), bytes.size()),
                      [this, generation](const std::error_code& ec, std::size_t) {
                        if (generation != generation_ || stopped_) return;
                        if (ec) return lost("write to " + where() + " failed: " + stream_->explain(ec));
                        writes_.pop_front();
                        if (!writes_.empty()) write_next();
                      });
  }

  void read() {
    const auto generation = generation_;
    stream_->async_read_some(
        asio::buffer(read_buffer_), [this, generation](const std::error_code& ec, std::size_t n) {
          if (generation != generation_ || stopped_) return;
          if (ec) {
            if (ec == asio::error::eof || transport::is_truncation(ec)) return lost("the server closed the connection");
            // Before the Welcome, a TLS alert is the server refusing this client (TLS 1.3 checks
            // the client's certificate after the client's side of the handshake is done).
            if (transport::is_tls_failure(ec) && !welcomed_) {
              rejected_ = true;
              return lost("refused by " + where() + " in TLS: " + stream_->explain(ec));
            }
            return lost("read from " + where() + " failed: " + stream_->explain(ec));
          }
          {
            const std::lock_guard lock(owner_.mutex_);
            owner_.stats_.bytes_received += n;
          }
          parser_->feed(std::span<const std::uint8_t>(read_buffer_.data(), n));
          for (;;) {
            auto next = parser_->next();
            if (next.status == ParseStatus::need_more) break;
            if (next.status == ParseStatus::bad)
              return lost("bad message from " + where() + ": " + next.error);
            if (!handle(*next.message, next.bytes)) return;
          }
          read();
        });
  }

  // false when the connection ended.
  bool handle(const wire::Message& message, std::span<const std::uint8_t> bytes) {
    switch (message.payload_type()) {
      case wire::Payload::Welcome: {
        const auto* welcome = message.payload_as_Welcome();
        if (welcomed_ || welcome->scene() == nullptr) {
          lost("unexpected or empty Welcome from " + where());
          return false;
        }
        welcomed_ = true;
        timer_.cancel();
        backoff_ = owner_.options_.reconnect.initial_delay;
        last_said_.clear();
        {
          const std::lock_guard lock(owner_.mutex_);
          owner_.scene_ = to_scene_info_data(*welcome->scene());
          ++owner_.stats_.connections;
          owner_.stats_.transport = stream_->description();
        }
        spdlog::info("connected to {}", where());
        owner_.set_state(ClientState::streaming);
        return true;
      }
      case wire::Payload::Frame: {
        if (!welcomed_) {
          lost("Frame before Welcome from " + where());
          return false;
        }
        const auto* frame = message.payload_as_Frame();
        ReceivedFrame received;
        received.receive_time_ns = wall_clock_ns();
        received.sequence = frame->sequence();
        received.buffer = std::make_shared<const Buffer>(
            std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
        // In double: a hostile send time must not overflow the subtraction.
        const double latency_ms = (static_cast<double>(received.receive_time_ns) -
                                   static_cast<double>(frame->send_time_ns())) / 1e6;
        {
          const std::lock_guard lock(owner_.mutex_);
          auto& s = owner_.stats_;
          received.index = s.frames_received++;
          if (last_sequence_ != 0 && received.sequence > last_sequence_ + 1)
            s.sequence_gaps += received.sequence - last_sequence_ - 1;
          s.last_sequence = received.sequence;
          s.latency_last_ms = latency_ms;
          s.latency_max_ms = std::max(s.latency_max_ms, latency_ms);
          owner_.latency_sum_ms_ += latency_ms;
          s.latency_mean_ms = owner_.latency_sum_ms_ / static_cast<double>(s.frames_received);
          if (const auto* r = frame->repairs(); r != nullptr && any_repairs(*r)) {
            if (s.frames_with_repairs++ == 0)
              spdlog::warn("{}: frame {} at t = {:.3f} s was repaired by the server's solver ({} speeds cut to the "
                           "limit, {} NaN, {} wall clamps, {} unconverged solves); later ones are only counted",
                           where(), received.sequence, frame->sim_time(), r->speed_limited(), r->non_finite(),
                           r->positions_clamped(), r->unconverged_solves());
          }
          const std::size_t cap = std::max<std::size_t>(1, owner_.options_.latency_samples);
          if (s.recent_latency_ms.size() < cap) {
            s.recent_latency_ms.push_back(latency_ms);
          } else {
            s.recent_latency_ms[owner_.latency_next_] = latency_ms;
            owner_.latency_next_ = (owner_.latency_next_ + 1) % cap;
          }
        }
        last_sequence_ = std::max(last_sequence_, received.sequence);
        {
          const std::lock_guard tap_lock(owner_.tap_mutex_);
          if (owner_.tap_) {
            std::optional<SceneInfoData> scene;
            {
              const std::lock_guard lock(owner_.mutex_);
              scene = owner_.scene_;
            }
            if (scene) owner_.tap_(received, *scene);
          }
        }
        if (const std::uint32_t every = owner_.options_.pick_every; every == 0) {
          owner_.mailbox_.publish(std::move(received));
        } else if (received.index % every == 0) {
          const std::lock_guard lock(owner_.mutex_);
          owner_.picked_.push_back(std::move(received));
          if (owner_.picked_.size() > std::max<std::size_t>(1, owner_.options_.pick_queue_frames)) {
            owner_.picked_.pop_front();
            ++owner_.picked_dropped_;
          }
        }
        return true;
      }
      case wire::Payload::ControlAck: {
        const auto* ack = message.payload_as_ControlAck();
        {
          const std::lock_guard lock(owner_.mutex_);
          owner_.acks_.push_back({ack->request_id(), ack->action(), ack->sim_time(), ack->paused(), ack->speed()});
          if (owner_.acks_.size() > 64) owner_.acks_.pop_front();
          ++owner_.stats_.control_acks;
        }
        owner_.changed_.notify_all();
        return true;
      }
      case wire::Payload::Error: {
        const auto* error = message.payload_as_Error();
        ServerError e{error->code(), error->message() ? error->message()->str() : std::string{}};
        spdlog::warn("server {} says: {}", where(), e.message);
        {
          const std::lock_guard lock(owner_.mutex_);
          owner_.server_error_ = e;
          if (e.code == wire::ErrorCode::ControlRefused) ++owner_.stats_.control_refusals;
        }
        owner_.changed_.notify_all();
        if (e.code == wire::ErrorCode::Unauthorized || e.code == wire::ErrorCode::VersionMismatch ||
            e.code == wire::ErrorCode::TlsRequired) {
          rejected_ = true;
          lost("refused by " + where() + ": " + e.message);
          return false;
        }
        return true;  // the server closes the connection itself when the error is fatal
      }
      case wire::Payload::Bye: {
        const auto* bye = message.payload_as_Bye();
        const std::string reason = bye->reason() ? bye->reason()->str() : std::string{};
        {
          const std::lock_guard lock(owner_.mutex_);
          owner_.bye_reason_ = reason;
        }
        lost("the server said Bye: " + reason);
        return false;
      }
      default:
        lost("unexpected " + std::string(payload_name(message.payload_type())) + " from " + where());
        return false;
    }
  }

  void lost(const std::string& reason) {
    if (stopped_) return;
    ++generation_;
    close_socket();
    timer_.cancel();
    {
      const std::lock_guard lock(owner_.mutex_);
      owner_.disconnect_reason_ = reason;
    }
    const bool was_streaming = welcomed_;
    welcomed_ = false;
    const auto& policy = owner_.options_.reconnect;
    if (was_streaming) {
      spdlog::info("disconnected from {}: {}", where(), reason);
    } else if (reason != last_said_) {
      // A failed attempt says why at once ("cannot connect to HOST:PORT: Connection refused"),
      // once per distinct reason, and that it goes on trying.
      spdlog::warn("{}{}", reason,
                   rejected_ || !policy.enabled
                       ? ""
                       : fmt::format("; retrying (every {:.1f} s at most)", std::chrono::duration<double>(policy.max_delay).count()));
    }
    last_said_ = reason;
    if (rejected_) {
      owner_.set_state(ClientState::rejected);
      return;
    }
    owner_.set_state(ClientState::server_gone);
    if (!policy.enabled) return;
    const auto generation = generation_;
    timer_.expires_after(backoff_);
    backoff_ = std::min(policy.max_delay,
                        std::chrono::milliseconds(static_cast<std::int64_t>(
                            static_cast<double>(backoff_.count()) * std::max(1.0, policy.factor))));
    timer_.async_wait([this, generation](const std::error_code& ec) {
      if (!ec && generation == generation_) connect();
    });
  }

  void close_socket() {
    if (stream_) stream_->close();
    writes_.clear();
  }

  StreamClient& owner_;
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> work_;
  asio::ip::tcp::resolver resolver_;
  // One per connection attempt: a TLS stream cannot be reused once it has ended.
  std::unique_ptr<transport::ByteStream> stream_, previous_stream_;
  asio::steady_timer timer_;
  std::vector<std::uint8_t> read_buffer_;
  std::unique_ptr<MessageParser> parser_;
  std::deque<SharedBuffer> writes_;
  std::uint64_t generation_ = 0;
  std::uint64_t last_sequence_ = 0;
  /// The last failure reason logged (a retry that fails the same way says nothing new).
  std::string last_said_;
  std::chrono::milliseconds backoff_{owner_.options_.reconnect.initial_delay};
  bool welcomed_ = false;
  bool rejected_ = false;
  bool stopped_ = false;
  std::thread thread_;
};

StreamClient::StreamClient(ClientOptions options) : options_(std::move(options)) {
  if (options_.tls.enabled) tls_context_ = transport::make_client_context(options_.tls);
}

StreamClient::~StreamClient() { stop(); }

void StreamClient::start() {
  if (connection_) return;
  connection_ = std::make_unique<Connection>(*this);
  connection_->start();
}

void StreamClient::stop() {
  if (!connection_) return;
  connection_->stop();
  connection_.reset();
  set_state(ClientState::stopped);
}

void StreamClient::set_state(ClientState state) {
  {
    const std::lock_guard lock(mutex_);
    state_ = state;
  }
  changed_.notify_all();
}

ClientState StreamClient::state() const {
  const std::lock_guard lock(mutex_);
  return state_;
}

bool StreamClient::wait_for_state(ClientState state, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return state_ == state; });
}

std::optional<SceneInfoData> StreamClient::scene_info() const {
  const std::lock_guard lock(mutex_);
  return scene_;
}

std::optional<ReceivedFrame> StreamClient::latest_frame() {
  if (options_.pick_every == 0) return mailbox_.take();
  const std::lock_guard lock(mutex_);
  if (picked_.empty()) return std::nullopt;
  ReceivedFrame oldest = std::move(picked_.front());
  picked_.pop_front();
  return oldest;
}

void StreamClient::set_frame_tap(FrameTap tap) {
  const std::lock_guard lock(tap_mutex_);
  tap_ = std::move(tap);
}

ClientStats StreamClient::stats() const {
  const std::lock_guard lock(mutex_);
  ClientStats s = stats_;
  s.frames_skipped = options_.pick_every == 0 ? mailbox_.replaced() : picked_dropped_;
  // Oldest first.
  if (s.recent_latency_ms.size() == std::max<std::size_t>(1, options_.latency_samples))
    std::rotate(s.recent_latency_ms.begin(),
                s.recent_latency_ms.begin() + static_cast<std::ptrdiff_t>(latency_next_),
                s.recent_latency_ms.end());
  return s;
}

std::uint32_t StreamClient::send_control(wire::ControlAction action, double value) {
  std::uint32_t id = 0;
  {
    const std::lock_guard lock(mutex_);
    id = next_request_id_++;
  }
  const double seek_time = action == wire::ControlAction::Seek ? value : 0;
  const double speed = action == wire::ControlAction::SetSpeed ? value : 0;
  if (connection_) connection_->send(encode_control(action, seek_time, id, speed));
  return id;
}

std::optional<ControlAckData> StreamClient::last_control_ack() const {
  const std::lock_guard lock(mutex_);
  if (acks_.empty()) return std::nullopt;
  return acks_.back();
}

std::optional<ControlAckData> StreamClient::wait_for_control_ack(
    std::uint32_t request_id, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  std::optional<ControlAckData> found;
  changed_.wait_for(lock, timeout, [&] {
    for (const auto& ack : acks_)
      if (ack.request_id == request_id) found = ack;
    return found.has_value();
  });
  return found;
}

std::optional<ServerError> StreamClient::last_server_error() const {
  const std::lock_guard lock(mutex_);
  return server_error_;
}

std::string StreamClient::last_disconnect_reason() const {
  const std::lock_guard lock(mutex_);
  return disconnect_reason_;
}

std::optional<std::string> StreamClient::bye_reason() const {
  const std::lock_guard lock(mutex_);
  return bye_reason_;
}

}  // namespace fluidcast::client
