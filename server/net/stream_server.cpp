#include "net/stream_server.hpp"

#include <asio/post.hpp>
#include <asio/strand.hpp>
#include <spdlog/spdlog.h>
#include <stdexcept>

#include "net/net_error.hpp"
#include "transport/byte_stream.hpp"

namespace fluidcast::net {

StreamServer::StreamServer(asio::io_context& io, Broadcaster& broadcaster,
                           StreamServerOptions options, ControlHandler control)
    : io_(io),
      broadcaster_(broadcaster),
      options_(std::move(options)),
      control_(std::move(control)),
      acceptor_(io),
      alive_(std::make_shared<StreamServer*>(this)) {}

StreamServer::~StreamServer() {
  *alive_ = nullptr;
  std::error_code ignored;
  acceptor_.close(ignored);
}

void StreamServer::start() {
  if (options_.tls.enabled()) tls_context_ = transport::make_server_context(options_.tls);
  std::error_code ec;
  const auto address = asio::ip::make_address(options_.bind_address, ec);
  if (ec)
    throw std::runtime_error("--bind '" + options_.bind_address + "' is not an IP address: " +
                             ec.message());
  const asio::ip::tcp::endpoint endpoint(address, options_.port);
  const auto where = options_.bind_address + ":" + std::to_string(options_.port);
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec) acceptor_.set_option(asio::ip::tcp::acceptor::reuse_address(true), ec);
  if (!ec) acceptor_.bind(endpoint, ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("cannot listen on " + where + ": " + ec.message());
  bound_port_ = acceptor_.local_endpoint().port();
  accept();
}

void StreamServer::accept() {
  acceptor_.async_accept(
      asio::make_strand(io_), [this, alive = alive_](const std::error_code& ec,
                                                     asio::ip::tcp::socket socket) {
        if (*alive == nullptr) return;
        if (ec) {
          if (!fail(ec, "accept")) return;  // cancelled: shutting down
          if (acceptor_.is_open()) accept();
          return;
        }
        auto closed = [alive](Session& s) {
          if (*alive != nullptr) (*alive)->on_session_closed(s);
        };
        bool full = false;
        std::shared_ptr<Session> session;
        auto stream = tls_context_ ? transport::make_tls_stream(std::move(socket), tls_context_,
                                                                asio::ssl::stream_base::server)
                                   : transport::make_plain_stream(std::move(socket));
        {
          const std::lock_guard lock(mutex_);
          if (shutting_down_) return;
          ++connections_;
          full = sessions_.size() >= options_.max_clients;
          if (full) {
            ++rejected_full_;
            session = std::make_shared<Session>(std::move(stream), broadcaster_,
                                                options_.session, ControlHandler{}, nullptr);
          } else {
            session = std::make_shared<Session>(std::move(stream), broadcaster_,
                                                options_.session, control_, closed);
            sessions_.push_back(session);
          }
        }
        if (full) {
          spdlog::warn("connection from {} refused: server full ({} clients)", session->peer(),
                       options_.max_clients);
          session->reject(wire::ErrorCode::ServerFull,
                          fmt::format("server full: {} clients is the maximum",
                                      options_.max_clients));
        } else {
          session->start();
        }
        accept();
      });
}

void StreamServer::on_session_closed(Session& session) {
  const std::lock_guard lock(mutex_);
  const auto c = session.counters();
  closed_totals_.frames_sent += c.frames_sent;
  closed_totals_.frames_dropped += c.frames_dropped;
  closed_totals_.bytes_sent += c.bytes_sent;
  std::erase_if(sessions_, [&session](const auto& s) { return s.get() == &session; });
}

void StreamServer::shutdown(const std::string& reason) {
  std::vector<std::shared_ptr<Session>> sessions;
  {
    const std::lock_guard lock(mutex_);
    shutting_down_ = true;
    sessions = sessions_;
  }
  asio::post(io_, [this, alive = alive_] {
    if (*alive == nullptr) return;
    std::error_code ignored;
    acceptor_.close(ignored);
  });
  for (const auto& s : sessions) s->shutdown(reason);
}

StreamServerCounters StreamServer::counters() const {
  const std::lock_guard lock(mutex_);
  StreamServerCounters total = closed_totals_;
  total.clients = 0;
  for (const auto& s : sessions_) {
    const auto c = s->counters();
    total.frames_sent += c.frames_sent;
    total.frames_dropped += c.frames_dropped;
    total.bytes_sent += c.bytes_sent;
    if (s->streaming()) ++total.clients;
  }
  total.connections = connections_;
  total.rejected_full = rejected_full_;
  return total;
}

std::vector<SessionSnapshot> StreamServer::sessions() const {
  const std::lock_guard lock(mutex_);
  std::vector<SessionSnapshot> out;
  for (const auto& s : sessions_) out.push_back({s->peer(), s->streaming(), s->counters()});
  return out;
}

}  // namespace fluidcast::net
