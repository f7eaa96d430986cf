// The viewer's UI model without a window: which Control each action sends, that what it shows
// follows the server's answers (not the requests), that refused control disables its widgets,
// and that its counters follow the frames, draws and the source's reports.
#include <gtest/gtest.h>

#include <vector>

#include "ui/viewer_model.hpp"

namespace fluidcast::ui {
namespace {

struct Sent {
  wire::ControlAction action;
  double value;
  std::uint32_t id;
};

render::SourceReport streaming_report() {
  render::SourceReport r;
  r.status = "streaming from 127.0.0.1:7878";
  r.address = "127.0.0.1:7878";
  return r;
}

// A producer on the far side: records the requests, answers when the test says so.
class FakeServer {
 public:
  ViewerModel::SendControl sender() {
    return [this](wire::ControlAction action, double value) -> std::uint32_t {
      if (!reachable) return 0;
      sent.push_back({action, value, next_id});
      return next_id++;
    };
  }
  // Answers request `index` of `sent` with the given state.
  void ack(std::size_t index, double sim_time, bool paused, double speed = 1) {
    ++report.control_replies;
    report.last_reply = render::ControlReply{sent.at(index).id, sent.at(index).action, sim_time, paused, speed};
  }
  void refuse(std::string why) {
    ++report.control_refusals;
    report.last_refusal = std::move(why);
  }

  std::vector<Sent> sent;
  render::SourceReport report = streaming_report();
  bool reachable = true;
  std::uint32_t next_id = 7;
};

SceneInfoData replay_scene(bool control) {
  SceneInfoData scene;
  scene.scene_name = "dam_break";
  scene.source = wire::Source::Replay;
  scene.start_time = 0;
  scene.end_time = 10;
  scene.control_allowed = control;
  return scene;
}

TEST(ViewerModel, SeekingSendsSeekAndTheShownTimeFollowsTheAck) {
  FakeServer server;
  ViewerModel model(server.sender());
  model.on_scene(replay_scene(true));
  model.on_report(server.report);
  model.on_frame(2.0, 120, 1000);
  ASSERT_TRUE(model.timeline_enabled());
  EXPECT_DOUBLE_EQ(model.timeline_fraction(), 0.2);

  model.seek(7.5);
  ASSERT_EQ(server.sent.size(), 1u);
  EXPECT_EQ(server.sent[0].action, wire::ControlAction::Seek);
  EXPECT_DOUBLE_EQ(server.sent[0].value, 7.5);
  EXPECT_TRUE(model.seek_pending());
  // Until the server answers, the timeline shows where the replay is, not where it was asked to go.
  model.on_report(server.report);
  EXPECT_DOUBLE_EQ(model.shown_time(), 2.0);

  // The server lands on its nearest frame, 7.48 s: that is what is shown.
  server.ack(0, 7.48, false);
  model.on_report(server.report);
  EXPECT_FALSE(model.seek_pending());
  EXPECT_DOUBLE_EQ(model.shown_time(), 7.48);
  EXPECT_DOUBLE_EQ(model.timeline_fraction(), 0.748);
  // Then the frames after it.
  model.on_frame(7.5, 451, 1000);
  EXPECT_DOUBLE_EQ(model.shown_time(), 7.5);
}

TEST(ViewerModel, SeeksAreClampedToTheRecordingAndAPausedServerAlsoSteps) {
  FakeServer server;
  ViewerModel model(server.sender());
  model.on_scene(replay_scene(true));
  model.on_report(server.report);
  model.toggle_pause();
  ASSERT_EQ(server.sent.size(), 1u);
  EXPECT_EQ(server.sent[0].action, wire::ControlAction::Pause);
  EXPECT_FALSE(model.paused()) << "paused before the server said so";
  server.ack(0, 1.0, true);
  model.on_report(server.report);
  EXPECT_TRUE(model.server_paused());
  EXPECT_TRUE(model.takes_frames()) << "a paused server's step and seek frames must still be shown";

  model.seek(25.0);
  ASSERT_EQ(server.sent.size(), 3u);
  EXPECT_EQ(server.sent[1].action, wire::ControlAction::Seek);
  EXPECT_DOUBLE_EQ(server.sent[1].value, 10.0);
  EXPECT_EQ(server.sent[2].action, wire::ControlAction::Step) << "paused: the frame at the target must come";
  model.seek_by(-30);
  EXPECT_DOUBLE_EQ(server.sent[3].value, 0.0);

  // Resume goes out as Resume once the server is paused.
  model.toggle_pause();
  EXPECT_EQ(server.sent.back().action, wire::ControlAction::Resume);
}

TEST(ViewerModel, SpeedFollowsTheAck) {
  FakeServer server;
  ViewerModel model(server.sender());
  model.on_scene(replay_scene(true));
  model.on_report(server.report);
  model.set_speed(2);
  ASSERT_EQ(server.sent.size(), 1u);
  EXPECT_EQ(server.sent[0].action, wire::ControlAction::SetSpeed);
  EXPECT_DOUBLE_EQ(server.sent[0].value, 2);
  EXPECT_DOUBLE_EQ(model.speed(), 1);
  server.ack(0, 3.0, false, 2);
  model.on_report(server.report);
  EXPECT_DOUBLE_EQ(model.speed(), 2);
}

TEST(ViewerModel, ControlsAreDisabledWhenTheServerDoesNotAllowControl) {
  FakeServer server;
  ViewerModel model(server.sender());
  model.on_scene(replay_scene(false));
  model.on_report(server.report);
  EXPECT_TRUE(model.is_replay());
  EXPECT_FALSE(model.control_enabled());
  EXPECT_FALSE(model.timeline_enabled());
  model.step();
  model.reset();
  model.seek(3);
  model.set_speed(2);
  EXPECT_TRUE(server.sent.empty()) << "nothing may go to a server that does not allow control";
  // Pause still works, for this window only.
  model.toggle_pause();
  EXPECT_TRUE(server.sent.empty());
  EXPECT_TRUE(model.paused());
  EXPECT_FALSE(model.takes_frames());
}

TEST(ViewerModel, ARefusalDisablesPauseAndStepUntilTheNextConnection) {
  FakeServer server;
  ViewerModel model(server.sender());
  SceneInfoData live = replay_scene(true);
  live.source = wire::Source::Live;
  model.on_scene(live);
  model.on_report(server.report);
  ASSERT_TRUE(model.control_enabled());
  model.step();
  ASSERT_EQ(server.sent.size(), 1u);
  server.refuse("control is not allowed on this server (start it with --allow-control)");
  model.on_report(server.report);
  EXPECT_FALSE(model.control_enabled());
  EXPECT_EQ(model.refusal(), "control is not allowed on this server (start it with --allow-control)");
  model.step();
  model.toggle_pause();
  EXPECT_EQ(server.sent.size(), 1u) << "a refused control must not be sent again";
  EXPECT_TRUE(model.paused()) << "pause falls back to this window";

  // A new connection (its scene) starts over.
  live.scene_name = "drop";
  model.on_scene(live);
  EXPECT_TRUE(model.control_enabled());
  EXPECT_TRUE(model.refusal().empty());
}

TEST(ViewerModel, ARefusedSeekDisablesOnlyTheTimeline) {
  FakeServer server;
  ViewerModel model(server.sender());
  model.on_scene(replay_scene(true));
  model.on_report(server.report);
  model.seek(4);
  server.refuse("this frame source cannot seek");
  model.on_report(server.report);
  EXPECT_FALSE(model.timeline_enabled());
  EXPECT_TRUE(model.control_enabled());
  model.step();
  EXPECT_EQ(server.sent.back().action, wire::ControlAction::Step);
}

TEST(ViewerModel, NoControlWhileDisconnected) {
  FakeServer server;
  ViewerModel model(server.sender());
  model.on_scene(replay_scene(true));
  server.report.connected = false;
  server.report.status = "waiting for server 127.0.0.1:7878";
  model.on_report(server.report);
  EXPECT_FALSE(model.control_enabled());
  EXPECT_EQ(model.figures().source_status, "waiting for server 127.0.0.1:7878");
}

TEST(ViewerModel, CountersFollowFramesDrawsAndReports) {
  FakeServer server;
  ViewerModel model(server.sender(), 0);
  SceneInfoData live;
  model.on_scene(live);
  EXPECT_TRUE(model.waiting());
  EXPECT_NE(model.summary(1.5).find("waiting for the first frame, 1.5 s"), std::string::npos) << model.summary(1.5);

  // One second: 30 frames received 1/30 s of simulation apart, 60 draws.
  for (int i = 0; i < 60; ++i) {
    const double now = (i + 1) / 60.0;
    if (i % 2 == 0) model.on_frame(0.5 * (i / 2 + 1) / 30.0, static_cast<std::uint64_t>(i / 2 + 1), 25925);
    model.on_draw(40000, now);
  }
  EXPECT_FALSE(model.waiting());
  const StatusFigures& f = model.figures();
  ASSERT_TRUE(f.rates_measured);
  EXPECT_NEAR(f.frames_per_second_drawn, 60, 1);
  EXPECT_NEAR(f.frames_per_second_received, 30, 1);
  EXPECT_NEAR(f.real_time_factor, 0.5, 0.02) << "half a simulated second per wall second";
  EXPECT_EQ(f.particles, 25925u);
  EXPECT_EQ(f.triangles, 40000u);
  EXPECT_EQ(f.sequence, 30u);

  server.report.frames_received = 41;  // the stream's own count: the mailbox skipped some
  server.report.frames_dropped = 3;
  server.report.frames_skipped = 7;
  server.report.frames_with_repairs = 2;
  server.report.latency_ms = 4.5;
  model.on_report(server.report);
  EXPECT_EQ(f.frames_received, 41u);
  EXPECT_EQ(f.frames_dropped, 3u);
  EXPECT_EQ(f.frames_skipped, 7u) << "skipped here, apart from the server's drops";
  EXPECT_EQ(f.frames_with_repairs, 2u);
  EXPECT_DOUBLE_EQ(f.latency_ms, 4.5);
  EXPECT_EQ(f.address, "127.0.0.1:7878");
}

TEST(ViewerModel, ASeekDoesNotCountAsSimulationSpeed) {
  FakeServer server;
  ViewerModel model(server.sender(), 0);
  model.on_scene(replay_scene(true));
  model.on_report(server.report);
  for (int i = 0; i < 40; ++i) {
    model.on_frame(i / 30.0, static_cast<std::uint64_t>(i), 10);
    model.on_draw(10, i / 30.0);
  }
  const double before = model.figures().real_time_factor;
  EXPECT_NEAR(before, 1.0, 0.05);
  model.seek(9);
  server.ack(0, 9.0, false);
  model.on_report(server.report);
  for (int i = 40; i < 60; ++i) {
    model.on_frame(9.0 + (i - 40) / 30.0, static_cast<std::uint64_t>(i), 10);
    model.on_draw(10, i / 30.0);
  }
  EXPECT_NEAR(model.figures().real_time_factor, before, 0.05) << "the 7 s jump is not simulation";
}

TEST(ViewerModel, RenderChangesAreTakenOnceAndClamped) {
  FakeServer server;
  ViewerModel model(server.sender());
  RenderChoice start;
  start.iso_level = 0.25f;
  start.grid = 80;
  model.set_render_choice(start);
  RenderChoice out;
  EXPECT_FALSE(model.take_render_change(out));
  model.render_choice().grid = 2000;
  ASSERT_TRUE(model.take_render_change(out));
  EXPECT_EQ(out.grid, kMaxGrid);
  EXPECT_FALSE(model.take_render_change(out));
  model.render_choice().iso_level = -1;  // not a level: the last good one stays
  EXPECT_FALSE(model.take_render_change(out));
  EXPECT_FLOAT_EQ(model.render_choice().iso_level, 0.25f);
}

}  // namespace
}  // namespace fluidcast::ui
