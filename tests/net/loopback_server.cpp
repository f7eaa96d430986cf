#include "loopback_server.hpp"

#include <asio/executor_work_guard.hpp>

namespace fluidcast::testing {

LoopbackServer::LoopbackServer(LoopbackOptions options)
    : source_(options.source),
      broadcaster_(source_.scene_info()),
      loop_(source_, broadcaster_, options.loop),
      io_(1) {
  server_ = std::make_unique<net::StreamServer>(
      io_, broadcaster_, options.server,
      options.allow_control ? loop_.control_handler() : net::ControlHandler{});
  server_->start();
  io_thread_ = std::thread([this] {
    auto work = asio::make_work_guard(io_);
    io_.run();
  });
  loop_.start();
}

LoopbackServer::~LoopbackServer() {
  loop_.stop();
  io_.stop();
  io_thread_.join();
  server_.reset();
}

}  // namespace fluidcast::testing
