#pragma once
/// Test support: a complete streaming server (synthetic source, frame loop, broadcaster, TCP
/// server on an io_context thread) listening on a free loopback port.

#include <asio/io_context.hpp>
#include <memory>
#include <thread>

#include "net/broadcaster.hpp"
#include "net/frame_loop.hpp"
#include "net/stream_server.hpp"
#include "net/stream_client.hpp"
#include "net/synthetic_source.hpp"

namespace fluidcast::testing {

/// Settings of a LoopbackServer: short timeouts so that tests stay fast.
struct LoopbackOptions {
  net::SyntheticOptions source{2000, 100.0f, 0.02f, wire::Encoding::F32};
  net::FrameLoopOptions loop;
  net::StreamServerOptions server = [] {
    net::StreamServerOptions o;
    o.port = 0;
    o.session.handshake_timeout = std::chrono::milliseconds(400);
    o.session.write_timeout = std::chrono::milliseconds(500);
    return o;
  }();
  bool allow_control = false;
};

/// An in-process fluidcast server on 127.0.0.1.
class LoopbackServer {
 public:
  explicit LoopbackServer(LoopbackOptions options = {});
  ~LoopbackServer();
  [[nodiscard]] std::uint16_t port() const { return server_->port(); }
  net::SyntheticSource& source() { return source_; }
  net::Broadcaster& broadcaster() { return broadcaster_; }
  net::FrameLoop& loop() { return loop_; }
  net::StreamServer& server() { return *server_; }

 private:
  net::SyntheticSource source_;
  net::Broadcaster broadcaster_;
  net::FrameLoop loop_;
  asio::io_context io_;
  std::unique_ptr<net::StreamServer> server_;
  std::thread io_thread_;
};

/// A good client beside hostile peers: still streaming on its first connection, with at least 10
/// frames received since `frames_before`.
void expect_good_client_unharmed(const client::StreamClient& good, std::uint64_t frames_before);

/// After a test's other peers are gone: the server holds exactly one session and the broadcaster
/// one subscriber, the good client's; once it is reset too, none. A peer must not leak either.
void expect_only_the_good_session_left(LoopbackServer& server, std::unique_ptr<client::StreamClient>& good);

}  // namespace fluidcast::testing
