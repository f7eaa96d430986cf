#include "net/session.hpp"

#include <fmt/format.h>

#include <asio/post.hpp>
#include <asio/write.hpp>
#include <spdlog/spdlog.h>

#include "net/auth_token.hpp"
#include "net/net_error.hpp"

namespace fluidcast::net {

namespace {
std::string endpoint_text(const asio::ip::tcp::socket& socket) {
  std::error_code ec;
  const auto ep = socket.remote_endpoint(ec);
  if (ec) return "unknown peer";
  // fmt rather than string concatenation: GCC 12 at -O3 reports a false -Wrestrict in
  // operator+(const char*, std::string&&).
  if (ep.address().is_v6()) return fmt::format("[{}]:{}", ep.address().to_string(), ep.port());
  return fmt::format("{}:{}", ep.address().to_string(), ep.port());
}
}  // namespace

Session::Session(std::unique_ptr<transport::ByteStream> stream, Broadcaster& broadcaster, SessionOptions options,
                 ControlHandler control, ClosedCallback on_closed)
    : stream_(std::move(stream)),
      handshake_timer_(stream_->socket().get_executor()),
      write_timer_(stream_->socket().get_executor()),
      broadcaster_(broadcaster),
      options_(std::move(options)),
      control_(std::move(control)),
      on_closed_(std::move(on_closed)),
      peer_(endpoint_text(stream_->socket())),
      parser_(ParserLimits{options_.max_message_bytes, 16, 64}) {}

bool Session::fail(const std::error_code& ec, std::string_view what) {
  return net::fail(ec, fmt::format("client {}: {}", peer_, what));
}

void Session::start() {
  asio::post(stream_->socket().get_executor(), [self = shared_from_this()] {
    std::error_code ignored;
    self->stream_->socket().set_option(asio::ip::tcp::no_delay(true), ignored);
    self->arm_handshake_timer();
    self->secure_then([self] { self->read(); });
  });
}

void Session::reject(wire::ErrorCode code, std::string text) {
  asio::post(stream_->socket().get_executor(), [self = shared_from_this(), code, text = std::move(text)] {
    self->arm_handshake_timer();
    self->secure_then([self, code, text] { self->send_and_close(encode_error(code, text), text); });
  });
}

void Session::secure_then(std::function<void()> then) {
  if (!stream_->encrypted()) {
    then();
    return;
  }
  phase_ = Phase::tls_handshake;
  sniff(std::move(then));
}

// Looks at the first bytes before handing them to OpenSSL: a plain fluidcast client on a TLS port
// gets a plain Error it can read and show, not a TLS alert it would take for a message length.
void Session::sniff(std::function<void()> then) {
  stream_->socket().async_wait(asio::ip::tcp::socket::wait_read, [self = shared_from_this(), then = std::move(then)](
                                                                      const std::error_code& ec) mutable {
    if (self->phase_ != Phase::tls_handshake) return;
    if (ec) {
      self->fail(ec, "waiting for the TLS handshake");
      self->close("connection failed before the TLS handshake");
      return;
    }
    std::array<unsigned char, 3> head{};
    std::error_code peek_ec;
    const std::size_t n = self->stream_->socket().receive(asio::buffer(head), asio::socket_base::message_peek, peek_ec);
    if (peek_ec || n == 0) {
      self->close("client closed the connection before the TLS handshake");
      return;
    }
    if (!transport::looks_like_tls(head.data(), n)) {
      const std::string text = "this server speaks TLS only: connect with --tls (and --tls-ca FILE for its CA)";
      spdlog::warn("client {}: plain TCP on the TLS port; answered in plain text that it needs --tls", self->peer_);
      self->stream_ = transport::make_plain_stream(std::move(self->stream_->socket()));
      self->phase_ = Phase::awaiting_hello;
      self->send_and_close(encode_error(wire::ErrorCode::TlsRequired, text), "plain TCP on the TLS port");
      return;
    }
    if (n < head.size()) {  // a record header still arriving: look again shortly (the timer bounds it)
      self->write_timer_.expires_after(std::chrono::milliseconds(5));
      self->write_timer_.async_wait([self, then = std::move(then)](const std::error_code& wait_ec) mutable {
        if (!wait_ec) self->sniff(std::move(then));
      });
      return;
    }
    self->stream_->async_handshake([self, then = std::move(then)](const std::error_code& hec) {
      if (self->phase_ != Phase::tls_handshake) return;
      if (hec) {
        const std::string why = self->stream_->explain(hec);
        spdlog::warn("client {}: TLS handshake failed: {}", self->peer_, why);
        self->close("TLS handshake failed: " + why);
        return;
      }
      self->phase_ = Phase::awaiting_hello;
      const std::string subject = self->stream_->peer_subject();
      spdlog::debug("client {}: {}{}", self->peer_, self->stream_->description(),
                    subject.empty() ? "" : ", certificate " + subject);
      then();
    });
  });
}

void Session::shutdown(std::string reason) {
  asio::post(stream_->socket().get_executor(), [self = shared_from_this(), reason = std::move(reason)] {
    if (self->phase_ == Phase::closing || self->phase_ == Phase::closed) return;
    if (self->phase_ == Phase::tls_handshake) return self->close("server shutdown");
    self->send_and_close(encode_bye(reason), "server shutdown");
  });
}

void Session::arm_handshake_timer() {
  handshake_timer_.expires_after(options_.handshake_timeout);
  handshake_timer_.async_wait([self = shared_from_this()](const std::error_code& ec) {
    if (ec) return;
    if (self->phase_ == Phase::tls_handshake) {
      spdlog::warn("client {}: no TLS handshake within {} ms, disconnecting", self->peer_,
                   self->options_.handshake_timeout.count());
      self->close("TLS handshake timed out");
      return;
    }
    if (self->phase_ != Phase::awaiting_hello) return;
    self->send_and_close(
        encode_error(wire::ErrorCode::HandshakeTimeout,
                     fmt::format("no Hello within {} ms", self->options_.handshake_timeout.count())),
        "handshake timed out");
  });
}

void Session::read() {
  stream_->async_read_some(
      asio::buffer(read_buffer_),
      [self = shared_from_this()](const std::error_code& ec, std::size_t n) {
        if (self->phase_ == Phase::closed) return;
        if (ec) {
          if (ec == asio::error::eof || transport::is_truncation(ec)) {
            // A half-closed socket sends nothing more: nothing left to wait for.
            self->close("client closed the connection");
          } else {
            const std::string why = self->stream_->explain(ec);
            self->fail(ec, "read");
            self->close("read failed: " + why);
          }
          return;
        }
        self->parser_.feed(std::span<const std::uint8_t>(self->read_buffer_.data(), n));
        for (;;) {
          if (self->phase_ == Phase::closing || self->phase_ == Phase::closed) return;
          const auto next = self->parser_.next();
          if (next.status == ParseStatus::need_more) break;
          if (next.status == ParseStatus::bad) {
            const bool tls = self->phase_ == Phase::awaiting_hello && n >= 3 &&
                             transport::looks_like_tls(self->read_buffer_.data(), 3);
            const std::string text =
                tls ? "the client speaks TLS, but this server is plain TCP (start it with --tls-cert and --tls-key)"
                    : "bad message from client: " + next.error;
            self->send_and_close(encode_error(wire::ErrorCode::BadMessage, text), text);
            return;
          }
          self->handle(*next.message);
        }
        if (self->phase_ == Phase::awaiting_hello || self->phase_ == Phase::streaming) self->read();
      });
}

void Session::handle(const wire::Message& message) {
  const auto type = message.payload_type();
  if (phase_ == Phase::awaiting_hello) {
    if (type != wire::Payload::Hello) {
      const std::string text =
          fmt::format("expected Hello as the first message, got {}", payload_name(type));
      send_and_close(encode_error(wire::ErrorCode::UnexpectedMessage, text), text);
      return;
    }
    handle_hello(*message.payload_as_Hello());
    return;
  }
  switch (type) {
    case wire::Payload::Control:
      handle_control(*message.payload_as_Control());
      break;
    case wire::Payload::Bye:
      close("client said Bye");
      break;
    default: {
      const std::string text =
          fmt::format("unexpected {} while streaming", payload_name(type));
      send_and_close(encode_error(wire::ErrorCode::UnexpectedMessage, text), text);
    }
  }
}

void Session::handle_hello(const wire::Hello& wire_hello) {
  const HelloData hello = to_hello_data(wire_hello);
  client_name_ = hello.client_name.substr(0, 64);
  if (hello.protocol_version != kProtocolVersion) {
    const std::string text =
        fmt::format("protocol version {} is not supported; this server speaks version {}",
                    hello.protocol_version, kProtocolVersion);
    send_and_close(encode_error(wire::ErrorCode::VersionMismatch, text), text);
    return;
  }
  if (!options_.token.empty() && !constant_time_equal(hello.token, options_.token)) {
    const std::string text = hello.token.empty() ? "this server requires a token"
                                                 : "the token is wrong";
    send_and_close(encode_error(wire::ErrorCode::Unauthorized, text), text);
    return;
  }
  handshake_timer_.cancel();
  phase_ = Phase::streaming;
  SceneInfoData scene = broadcaster_.scene_info();
  scene.control_allowed = static_cast<bool>(control_);
  send_reply(encode_welcome(options_.server_name, scene));
  spdlog::info("client {} ('{}') joined", peer_, client_name_);
  if (hello.want_frames) {
    wants_speed_ = (hello.want_extras & static_cast<std::uint32_t>(wire::Extras::Speed)) != 0;
    {
      const std::lock_guard lock(mutex_);
      accepting_frames_ = true;
    }
    streaming_flag_ = true;
    broadcaster_.subscribe(shared_from_this());
  }
}

void Session::handle_control(const wire::Control& control) {
  const ControlRequest request{control.action(), control.seek_time(), control.request_id(), control.speed()};
  if (!control_) {
    send_reply(encode_error(wire::ErrorCode::ControlRefused,
                            "control is not allowed on this server (start it with --allow-control)"));
    return;
  }
  control_(request, [weak = weak_from_this(), request](const ControlResult& result) {
    const auto self = weak.lock();
    if (!self) return;
    asio::post(self->stream_->socket().get_executor(), [self, request, result] {
      if (self->phase_ != Phase::streaming) return;
      if (result.accepted)
        self->send_reply(encode_control_ack(request.request_id, request.action, result.sim_time,
                                            result.paused, result.speed));
      else
        self->send_reply(encode_error(wire::ErrorCode::ControlRefused, result.error));
    });
  });
}

void Session::on_frame(const EncodedFrame& frame) {
  bool schedule = false;
  {
    const std::lock_guard lock(mutex_);
    // By the loop's stream index, not the wire sequence: a replay's goes back when it loops or
    // seeks back, and every one of those frames is new to this client.
    if (!accepting_frames_ || frame.stream_index <= last_stream_index_) return;
    last_stream_index_ = frame.stream_index;
    frames_.push_back(frame.variant(wants_speed_.load()));
    if (frames_.size() > options_.queue_depth) {
      frames_.pop_front();
      ++counters_.frames_dropped;
    }
    counters_.max_queued_frames = std::max(counters_.max_queued_frames, frames_.size());
    if (!write_scheduled_) schedule = write_scheduled_ = true;
  }
  if (schedule) asio::post(stream_->socket().get_executor(), [self = shared_from_this()] { self->write_next(); });
}

void Session::send_reply(SharedBuffer reply) {
  bool schedule = false;
  bool overflow = false;
  {
    const std::lock_guard lock(mutex_);
    if (replies_.size() >= options_.max_pending_replies) {
      overflow = true;
    } else {
      replies_.push_back(std::move(reply));
      if (!write_scheduled_) schedule = write_scheduled_ = true;
    }
  }
  if (overflow) {
    close("client sends requests without reading the replies");
    return;
  }
  if (schedule) write_next();
}

void Session::send_and_close(SharedBuffer last, std::string reason) {
  if (phase_ == Phase::closing || phase_ == Phase::closed) return;
  {
    const std::lock_guard lock(mutex_);
    accepting_frames_ = false;
    frames_.clear();
  }
  broadcaster_.unsubscribe(this);
  handshake_timer_.cancel();
  phase_ = Phase::closing;
  close_reason_ = std::move(reason);
  // Whatever happens to the last write, the connection goes within the write timeout.
  handshake_timer_.expires_after(options_.write_timeout);
  handshake_timer_.async_wait([self = shared_from_this()](const std::error_code& ec) {
    if (!ec) self->close(self->close_reason_ + " (the last message was not taken in time)");
  });
  bool schedule = false;
  {
    const std::lock_guard lock(mutex_);
    replies_.push_back(std::move(last));
    if (!write_scheduled_) schedule = write_scheduled_ = true;
  }
  if (schedule) write_next();
}

void Session::write_next() {
  if (phase_ == Phase::closed) return;
  SharedBuffer next;
  {
    const std::lock_guard lock(mutex_);
    if (!replies_.empty()) {
      next = std::move(replies_.front());
      replies_.pop_front();
    } else if (!frames_.empty()) {
      next = std::move(frames_.front());
      frames_.pop_front();
    } else {
      write_scheduled_ = false;
    }
  }
  if (!next) {
    if (phase_ == Phase::closing) close(close_reason_);
    return;
  }
  in_flight_ = std::move(next);
  const std::uint64_t generation = ++write_generation_;
  write_timer_.expires_after(options_.write_timeout);
  write_timer_.async_wait([self = shared_from_this(), generation](const std::error_code& ec) {
    if (ec || generation != self->write_generation_ || !self->in_flight_) return;
    spdlog::warn("client {}: no write progress for {} ms, disconnecting", self->peer_,
                 self->options_.write_timeout.count());
    self->close("client stopped reading");
  });
  const auto bytes = in_flight_->bytes();
  stream_->async_write(
      asio::buffer(bytes.data(), bytes.size()),
      [self = shared_from_this()](const std::error_code& ec, std::size_t written) {
        if (self->phase_ == Phase::closed) return;
        const bool was_frame = self->in_flight_ &&
                               message_root(self->in_flight_->bytes())->payload_type() ==
                                   wire::Payload::Frame;
        self->in_flight_.reset();
        self->write_timer_.cancel();
        if (ec) {
          self->fail(ec, "write");
          self->close("write failed");
          return;
        }
        {
          const std::lock_guard lock(self->mutex_);
          self->counters_.bytes_sent += written;
          if (was_frame) ++self->counters_.frames_sent;
        }
        self->write_next();
      });
}

void Session::close(const std::string& reason) {
  if (phase_ == Phase::closed) return;
  const bool was_streaming = phase_ == Phase::streaming || streaming_flag_.load();
  phase_ = Phase::closed;
  streaming_flag_ = false;
  {
    const std::lock_guard lock(mutex_);
    accepting_frames_ = false;
    frames_.clear();
    replies_.clear();
  }
  broadcaster_.unsubscribe(this);
  handshake_timer_.cancel();
  write_timer_.cancel();
  stream_->close();
  if (was_streaming)
    spdlog::info("client {} ('{}') left: {}", peer_, client_name_, reason);
  else
    spdlog::info("connection from {} closed: {}", peer_, reason);
  if (on_closed_) on_closed_(*this);
}

SessionCounters Session::counters() const {
  const std::lock_guard lock(mutex_);
  return counters_;
}

}  // namespace fluidcast::net
