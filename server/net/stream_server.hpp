#pragma once
/// The TCP side of fluidcast-server: accepts connections, enforces --max-clients, creates one
/// Session per connection and says Bye to all of them on shutdown.

#include <asio/io_context.hpp>
#include <asio/ip/tcp.hpp>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "net/broadcaster.hpp"
#include "net/control.hpp"
#include "net/session.hpp"
#include "transport/tls_context.hpp"

namespace fluidcast::net {

/// Settings of the StreamServer.
struct StreamServerOptions {
  std::string bind_address = "127.0.0.1";
  /// 0 picks a free port (tests); see port().
  std::uint16_t port = kDefaultPort;
  std::size_t max_clients = 32;
  SessionOptions session;
  /// TLS on every connection when enabled (a certificate and key given); else plain TCP.
  transport::TlsServerConfig tls;
};

/// What one connected client looks like from the outside (stats, tests).
struct SessionSnapshot {
  std::string peer;
  bool streaming = false;
  SessionCounters counters;
};

/// Totals over every session the server has had, open or closed.
struct StreamServerCounters {
  std::size_t clients = 0;
  std::uint64_t connections = 0;
  std::uint64_t rejected_full = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_dropped = 0;
  std::uint64_t bytes_sent = 0;
};

/// Accepts clients on one address; all its work runs on the given io_context.
class StreamServer {
 public:
  /// `control` may be empty: Control messages are then refused with an Error.
  StreamServer(asio::io_context& io, Broadcaster& broadcaster, StreamServerOptions options,
               ControlHandler control);
  ~StreamServer();
  StreamServer(const StreamServer&) = delete;
  StreamServer& operator=(const StreamServer&) = delete;

  /// Loads the TLS certificate and key (if any), binds and listens. Throws std::runtime_error
  /// naming the file or address when that fails.
  void start();
  /// The port actually bound.
  [[nodiscard]] std::uint16_t port() const { return bound_port_; }
  /// Stops accepting and sends Bye to every client (any thread).
  void shutdown(const std::string& reason);
  [[nodiscard]] StreamServerCounters counters() const;
  [[nodiscard]] std::vector<SessionSnapshot> sessions() const;

 private:
  void accept();
  void on_session_closed(Session& session);

  asio::io_context& io_;
  Broadcaster& broadcaster_;
  StreamServerOptions options_;
  ControlHandler control_;
  asio::ip::tcp::acceptor acceptor_;
  std::shared_ptr<asio::ssl::context> tls_context_;
  std::uint16_t bound_port_ = 0;

  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<Session>> sessions_;
  bool shutting_down_ = false;
  StreamServerCounters closed_totals_;
  std::uint64_t connections_ = 0;
  std::uint64_t rejected_full_ = 0;
  // Lets session callbacks see whether the server still exists.
  std::shared_ptr<StreamServer*> alive_;
};

}  // namespace fluidcast::net
