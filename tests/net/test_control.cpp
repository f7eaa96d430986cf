// Control over the wire: pause freezes simulated time, step advances exactly one frame,
// resume continues; without control allowed, an Error and the connection stays.
#include <gtest/gtest.h>

#include <thread>

#include "loopback_server.hpp"
#include "net/stream_client.hpp"

namespace fluidcast::testing {
namespace {

using namespace std::chrono_literals;
using client::ClientState;
using client::StreamClient;

// Highest sim_time among the frames taken from the mailbox for `how_long`.
double newest_sim_time(StreamClient& c, std::chrono::milliseconds how_long, double newest = -1) {
  const auto deadline = std::chrono::steady_clock::now() + how_long;
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto f = c.latest_frame()) newest = std::max(newest, f->frame()->sim_time());
    std::this_thread::sleep_for(2ms);
  }
  return newest;
}

TEST(Control, PauseFreezesStepAdvancesOneFrameResumeContinues) {
  LoopbackOptions options;
  options.allow_control = true;
  LoopbackServer server(options);
  client::ClientOptions o;
  o.port = server.port();
  StreamClient client(o);
  client.start();
  ASSERT_TRUE(client.wait_for_state(ClientState::streaming, 5s));
  EXPECT_TRUE(client.scene_info()->control_allowed);
  std::this_thread::sleep_for(100ms);

  const auto pause = client.wait_for_control_ack(client.send_control(wire::ControlAction::Pause), 3s);
  ASSERT_TRUE(pause.has_value());
  EXPECT_TRUE(pause->paused);
  const double frozen = pause->sim_time;
  EXPECT_GT(frozen, 0.0);
  EXPECT_LE(newest_sim_time(client, 300ms), frozen);  // nothing newer arrives while paused

  const double dt = 1.0 / 100.0;
  const auto step = client.wait_for_control_ack(client.send_control(wire::ControlAction::Step), 3s);
  ASSERT_TRUE(step.has_value());
  EXPECT_TRUE(step->paused);
  EXPECT_NEAR(step->sim_time, frozen + dt, 1e-9);
  EXPECT_NEAR(newest_sim_time(client, 300ms), frozen + dt, 1e-9);  // exactly one more frame

  const auto resume = client.wait_for_control_ack(client.send_control(wire::ControlAction::Resume), 3s);
  ASSERT_TRUE(resume.has_value());
  EXPECT_FALSE(resume->paused);
  EXPECT_GT(newest_sim_time(client, 300ms), frozen + 5 * dt);
  EXPECT_EQ(client.state(), ClientState::streaming);
}

// SetSpeed paces frames at a multiple of the scene's rate; the ControlAck carries the speed in
// force; a speed outside the accepted range is refused and changes nothing.
TEST(Control, SetSpeedSlowsThePacingAndOutOfRangeSpeedsAreRefused) {
  LoopbackOptions options;
  options.allow_control = true;
  LoopbackServer server(options);
  client::ClientOptions o;
  o.port = server.port();
  StreamClient client(o);
  client.start();
  ASSERT_TRUE(client.wait_for_state(ClientState::streaming, 5s));
  const auto advance_over = [&](std::chrono::milliseconds wall) {
    const double from = newest_sim_time(client, 50ms);
    return newest_sim_time(client, wall, from) - from;
  };
  // At speed 1 the scene's 100 frames/s: well over a quarter of the wall time.
  EXPECT_GT(advance_over(600ms), 0.25 * 0.6 + 0.03);

  const auto slow = client.wait_for_control_ack(client.send_control(wire::ControlAction::SetSpeed, 0.25), 3s);
  ASSERT_TRUE(slow.has_value());
  EXPECT_DOUBLE_EQ(slow->speed, 0.25);
  EXPECT_FALSE(slow->paused);
  // A quarter of real time at most (a loaded machine only makes it slower), and still running.
  const double slowed = advance_over(600ms);
  EXPECT_LE(slowed, 0.25 * 0.65 + 0.02);
  EXPECT_GT(slowed, 0.0);

  const auto too_fast = client.send_control(wire::ControlAction::SetSpeed, 1000);
  EXPECT_FALSE(client.wait_for_control_ack(too_fast, 500ms).has_value());
  ASSERT_TRUE(client.last_server_error().has_value());
  EXPECT_EQ(client.last_server_error()->code, wire::ErrorCode::ControlRefused);
  EXPECT_NE(client.last_server_error()->message.find("speed 1000"), std::string::npos)
      << client.last_server_error()->message;
  EXPECT_EQ(client.stats().control_refusals, 1u);
  EXPECT_EQ(client.stats().control_acks, 1u);
  const auto pause = client.wait_for_control_ack(client.send_control(wire::ControlAction::Pause), 3s);
  ASSERT_TRUE(pause.has_value());
  EXPECT_DOUBLE_EQ(pause->speed, 0.25) << "the refused speed must not have been applied";
  EXPECT_EQ(client.state(), ClientState::streaming);
}

TEST(Control, RefusedWithoutAllowControlAndTheConnectionStays) {
  LoopbackServer server;
  client::ClientOptions o;
  o.port = server.port();
  StreamClient client(o);
  client.start();
  ASSERT_TRUE(client.wait_for_state(ClientState::streaming, 5s));
  EXPECT_FALSE(client.scene_info()->control_allowed);
  const auto id = client.send_control(wire::ControlAction::Pause);
  EXPECT_FALSE(client.wait_for_control_ack(id, 500ms).has_value());
  ASSERT_TRUE(client.last_server_error().has_value());
  EXPECT_EQ(client.last_server_error()->code, wire::ErrorCode::ControlRefused);
  EXPECT_NE(client.last_server_error()->message.find("--allow-control"), std::string::npos);
  const auto before = client.stats().frames_received;
  std::this_thread::sleep_for(300ms);
  EXPECT_GT(client.stats().frames_received, before + 5);  // still streaming, not paused
  EXPECT_EQ(client.state(), ClientState::streaming);
  EXPECT_EQ(client.stats().connections, 1u);
}

}  // namespace
}  // namespace fluidcast::testing
