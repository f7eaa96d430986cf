// Streaming over real loopback TCP with an in-process server: handshake, frame order and
// content, many clients, a client that stops reading, q16, Bye and reconnection.
#include <gtest/gtest.h>

#include <sys/socket.h>

#include <thread>

#include "loopback_server.hpp"
#include "net/stream_client.hpp"
#include "raw_peer.hpp"

namespace fluidcast::testing {
namespace {

using namespace std::chrono_literals;
using client::ClientOptions;
using client::ClientState;
using client::StreamClient;

ClientOptions options_for(std::uint16_t port, std::string name = "test-client") {
  ClientOptions o;
  o.port = port;
  o.client_name = std::move(name);
  o.reconnect.initial_delay = 50ms;
  o.reconnect.max_delay = 200ms;
  return o;
}

// Waits until `predicate` holds or `timeout` passes.
template <class Predicate>
bool eventually(Predicate predicate, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (predicate()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return predicate();
}

TEST(Streaming, WelcomeMatchesTheSceneThenFramesWithIncreasingSequence) {
  LoopbackServer server;
  StreamClient client(options_for(server.port()));
  client.start();
  ASSERT_TRUE(client.wait_for_state(ClientState::streaming, 5s)) << client.last_disconnect_reason();
  const auto scene = client.scene_info();
  ASSERT_TRUE(scene.has_value());
  EXPECT_EQ(*scene, server.broadcaster().scene_info());
  EXPECT_EQ(scene->particle_count, 2000u);

  std::uint64_t last = 0;
  int frames = 0;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  std::vector<wire::Particle> particles;
  while (frames < 20 && std::chrono::steady_clock::now() < deadline) {
    const auto received = client.latest_frame();
    if (!received) {
      std::this_thread::sleep_for(1ms);
      continue;
    }
    EXPECT_GT(received->sequence, last);
    last = received->sequence;
    ++frames;
    const auto* frame = received->frame();
    ASSERT_NE(frame, nullptr);
    EXPECT_EQ(frame->sequence(), received->sequence);
    decode_particles(*frame, particles);
    ASSERT_EQ(particles.size(), 2000u);
    for (std::size_t i = 0; i < particles.size(); i += 97) {
      const Vec3f p = net::SyntheticSource::position(i, frame->sim_time());
      EXPECT_EQ(particles[i].x(), p.x);
      EXPECT_EQ(particles[i].z(), p.z);
    }
  }
  EXPECT_EQ(frames, 20);
  const auto stats = client.stats();
  EXPECT_GE(stats.frames_received, 20u);
  EXPECT_GE(stats.latency_mean_ms, 0.0);
  EXPECT_EQ(stats.connections, 1u);
}

double delivered_fraction(const client::ClientStats& s) {
  const auto span = s.frames_received + s.sequence_gaps;
  return span == 0 ? 0.0 : static_cast<double>(s.frames_received) / static_cast<double>(span);
}

TEST(Streaming, EightClientsEachReceiveAtLeast95PercentOfFrames) {
  LoopbackOptions options;
  options.source.particle_count = 1000;
  options.source.frame_rate = 60.0f;
  LoopbackServer server(options);
  std::vector<std::unique_ptr<StreamClient>> clients;
  for (int i = 0; i < 8; ++i) {
    clients.push_back(std::make_unique<StreamClient>(options_for(server.port(), "c" + std::to_string(i))));
    clients.back()->start();
  }
  for (auto& c : clients) ASSERT_TRUE(c->wait_for_state(ClientState::streaming, 5s));
  const auto produced_before = server.loop().counters().frames;
  std::this_thread::sleep_for(2s);
  const auto produced = server.loop().counters().frames - produced_before;
  ASSERT_GT(produced, 30u);
  for (auto& c : clients) {
    const auto s = c->stats();
    EXPECT_GE(delivered_fraction(s), 0.95) << s.frames_received << " received, " << s.sequence_gaps << " missed";
    EXPECT_GE(static_cast<double>(s.frames_received), 0.95 * static_cast<double>(produced));
  }
}

TEST(Streaming, ClientThatStopsReadingIsDroppedWithoutHurtingOthers) {
  LoopbackOptions options;
  options.source.particle_count = 10000;  // 160 KB frames fill the stuck socket quickly
  options.source.frame_rate = 50.0f;
  options.server.session.write_timeout = 600ms;
  LoopbackServer server(options);
  StreamClient good(options_for(server.port(), "good"));
  good.start();
  ASSERT_TRUE(good.wait_for_state(ClientState::streaming, 5s));
  // Baseline: the simulation rate with only the good client, over one second.
  std::this_thread::sleep_for(200ms);
  const auto baseline_start = server.loop().counters();
  const auto b0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(1s);
  const auto baseline_end = server.loop().counters();
  const double baseline_rate =
      static_cast<double>(baseline_end.frames - baseline_start.frames) /
      std::chrono::duration<double>(std::chrono::steady_clock::now() - b0).count();
  const auto before = server.loop().counters();
  const auto t0 = std::chrono::steady_clock::now();
  const auto good_before = good.stats();

  RawPeer stuck(server.port(), 4096);
  HelloData hello;
  hello.client_name = "stuck";
  ASSERT_TRUE(stuck.send(encode_hello(hello)));
  // Never read. Watch its queue while the server still has it.
  const std::string stuck_peer = "127.0.0.1:" + std::to_string(stuck.local_port());
  std::size_t max_queued = 0;
  std::uint64_t dropped = 0;
  bool seen = false;
  const bool disconnected = eventually(
      [&] {
        bool present = false;
        for (const auto& s : server.server().sessions()) {
          if (s.peer != stuck_peer) continue;
          present = seen = true;
          max_queued = std::max(max_queued, s.counters.max_queued_frames);
          dropped = std::max(dropped, s.counters.frames_dropped);
        }
        return seen && !present;
      },
      8s);
  EXPECT_TRUE(disconnected) << "the stuck client was not disconnected";
  EXPECT_LE(max_queued, 3u);
  EXPECT_GT(dropped, 0u) << "the stuck client's queue never overflowed";

  std::this_thread::sleep_for(300ms);
  const auto after = server.loop().counters();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rate = static_cast<double>(after.frames - before.frames) / wall;
  EXPECT_GE(rate, 0.9 * baseline_rate) << "the simulation slowed down while a client was stuck";
  const auto good_after = good.stats();
  client::ClientStats during;
  during.frames_received = good_after.frames_received - good_before.frames_received;
  during.sequence_gaps = good_after.sequence_gaps - good_before.sequence_gaps;
  EXPECT_GE(delivered_fraction(during), 0.95);
  EXPECT_EQ(good.state(), ClientState::streaming);
}

TEST(Streaming, Q16FramesDecodeWithinHalfAQuantisationStep) {
  LoopbackOptions options;
  options.source.encoding = wire::Encoding::Q16;
  LoopbackServer server(options);
  StreamClient client(options_for(server.port()));
  client.start();
  ASSERT_TRUE(client.wait_for_state(ClientState::streaming, 5s));
  EXPECT_EQ(client.scene_info()->encoding, wire::Encoding::Q16);
  std::optional<client::ReceivedFrame> received;
  ASSERT_TRUE(eventually([&] { return (received = client.latest_frame()).has_value(); }, 5s));
  const auto* frame = received->frame();
  ASSERT_NE(frame->particles_q16(), nullptr);
  EXPECT_EQ(frame->particles(), nullptr);
  std::vector<wire::Particle> particles;
  decode_particles(*frame, particles);
  ASSERT_EQ(particles.size(), 2000u);
  double worst = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Vec3f p = net::SyntheticSource::position(i, frame->sim_time());
    worst = std::max({worst, std::abs(double(particles[i].x()) - p.x),
                      std::abs(double(particles[i].y()) - p.y),
                      std::abs(double(particles[i].z()) - p.z)});
  }
  EXPECT_LE(worst, 0.5 / 65535.0 + 1e-7);
}

TEST(Streaming, ByeOnShutdownThenReconnectWhenTheServerComesBack) {
  auto server = std::make_unique<LoopbackServer>();
  const std::uint16_t port = server->port();
  StreamClient client(options_for(port));
  client.start();
  ASSERT_TRUE(client.wait_for_state(ClientState::streaming, 5s));
  server->server().shutdown("maintenance");
  ASSERT_TRUE(client.wait_for_state(ClientState::server_gone, 3s));
  EXPECT_EQ(client.bye_reason(), std::optional<std::string>("maintenance"));
  server.reset();

  LoopbackOptions options;
  options.server.port = port;
  LoopbackServer again(options);
  ASSERT_TRUE(eventually([&] { return client.state() == ClientState::streaming; }, 5s))
      << client.last_disconnect_reason();
  EXPECT_EQ(client.stats().connections, 2u);
  std::optional<client::ReceivedFrame> received;
  EXPECT_TRUE(eventually([&] { return (received = client.latest_frame()).has_value(); }, 5s));
}

TEST(Streaming, ConnectsOverIpv6Loopback) {
  LoopbackOptions options;
  options.server.bind_address = "::1";
  std::unique_ptr<LoopbackServer> server;
  try {
    server = std::make_unique<LoopbackServer>(options);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "no IPv6 loopback on this machine: " << e.what();
  }
  auto o = options_for(server->port());
  o.host = "::1";
  StreamClient client(o);
  client.start();
  ASSERT_TRUE(client.wait_for_state(ClientState::streaming, 5s)) << client.last_disconnect_reason();
}

}  // namespace
}  // namespace fluidcast::testing
