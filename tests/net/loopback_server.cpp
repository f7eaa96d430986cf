#include "loopback_server.hpp"

#include <asio/executor_work_guard.hpp>
#include <gtest/gtest.h>

#include <thread>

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

void expect_good_client_unharmed(const client::StreamClient& good, std::uint64_t frames_before) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (good.stats().frames_received < frames_before + 10 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_GE(good.stats().frames_received, frames_before + 10);
  EXPECT_EQ(good.state(), client::ClientState::streaming);
  EXPECT_EQ(good.stats().connections, 1u);
}

void expect_only_the_good_session_left(LoopbackServer& server, std::unique_ptr<client::StreamClient>& good) {
  const auto settled = [&](std::size_t n) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while ((server.server().sessions().size() != n || server.broadcaster().subscriber_count() != n) &&
           std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  };
  settled(1);
  EXPECT_EQ(server.server().sessions().size(), 1u) << "sessions left behind";
  EXPECT_EQ(server.broadcaster().subscriber_count(), 1u) << "broadcaster subscribers left behind";
  good.reset();
  settled(0);
  EXPECT_TRUE(server.server().sessions().empty());
  EXPECT_EQ(server.broadcaster().subscriber_count(), 0u);
}

}  // namespace fluidcast::testing
