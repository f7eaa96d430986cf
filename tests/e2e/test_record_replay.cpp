// Record a live run with the real server, replay it with the real server to real clients:
// frames arrive byte-identical, in order, with the recorded times; seeking delivers the frame
// nearest the asked time to every client; a recording server killed with SIGKILL leaves a file
// that `fluidcast-rec recover` turns into one `verify` accepts, with no complete frame lost.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include "damage.hpp"
#include "e2e_support.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_verifier.hpp"
#include "mcap/recording_reader.hpp"
#include "frame_source_options.hpp"
#include "net/stream_client.hpp"
#include "recording_frame_sources.hpp"
#include "protocol/message_parser.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::testing {
namespace {

using namespace std::chrono_literals;

// Runs the server to the end of a short scene with --record; returns the recording's path.
std::string record_run(const std::string& dir, const std::string& seconds) {
  const std::string path = dir + "/run.mcap";
  const auto result = run_program(FLUIDCAST_SERVER_EXE,
                                  {"--scene", "seed_box", "--pace", "max", "--duration", seconds, "--port",
                                   "0", "--record", path, "--record-chunk-bytes", "16384"},
                                  120s);
  EXPECT_EQ(result.exit_code, 0) << result.output;
  return path;
}

client::StreamClient make_client(std::uint16_t port, const std::string& name) {
  client::ClientOptions options;
  options.port = port;
  options.client_name = name;
  options.reconnect.enabled = false;
  return client::StreamClient(options);
}

TEST(RecordReplay, ReplayIsByteIdenticalInOrderWithRecordedTimes) {
  const std::string dir = scratch_dir();
  const std::string path = record_run(dir, "1");
  mcap::RecordingReader reader(path);
  ASSERT_EQ(reader.frame_count(), 60u) << "1 s at 60 frames/s";
  std::vector<mcap::RecordedFrame> recorded;
  for (std::size_t i = 0; i < reader.frame_count(); ++i) recorded.push_back(reader.read_frame(i));

  std::uint16_t port = 0;
  // Paused until our client is in, at half speed so that the client never misses a frame.
  auto server = start_server({"--replay", path, "--paused", "--allow-control", "--speed", "0.5"}, port);
  ASSERT_NE(port, 0) << server->output();
  auto client = make_client(port, "replay-check");
  client.start();
  ASSERT_TRUE(client.wait_for_state(client::ClientState::streaming, 10s));
  const auto scene = client.scene_info();
  ASSERT_TRUE(scene.has_value());
  EXPECT_EQ(scene->source, wire::Source::Replay);
  EXPECT_EQ(scene->scene_name, "seed_box");
  EXPECT_NEAR(scene->start_time, recorded.front().sim_time, 1e-9);
  EXPECT_NEAR(scene->end_time, recorded.back().sim_time, 1e-9);
  // Paused, the first frame comes at once: taken before Resume, so that the mailbox (which keeps
  // only the newest) cannot lose it to the second.
  std::vector<client::ReceivedFrame> received;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (received.empty() && std::chrono::steady_clock::now() < deadline) {
    if (auto frame = client.latest_frame()) received.push_back(std::move(*frame));
    else std::this_thread::sleep_for(1ms);
  }
  ASSERT_EQ(received.size(), 1u) << "no first frame while paused\n" << server->output();
  (void)client.send_control(wire::ControlAction::Resume);

  while (received.size() < recorded.size() && std::chrono::steady_clock::now() < deadline) {
    if (auto frame = client.latest_frame()) {
      received.push_back(std::move(*frame));
    } else {
      std::this_thread::sleep_for(1ms);
    }
  }
  ASSERT_EQ(received.size(), recorded.size()) << server->output();
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    // Every byte as recorded but the send time, which is the replay's (network latency).
    const auto sent_copy = with_send_time(recorded[i].message, 0), got_copy = with_send_time(received[i].buffer, 0);
    const auto sent = sent_copy->bytes();
    const auto got = got_copy->bytes();
    ASSERT_EQ(got.size(), sent.size()) << "frame " << i;
    EXPECT_EQ(std::memcmp(got.data(), sent.data(), sent.size()), 0) << "frame " << i << " differs";
    const std::int64_t sent_at = received[i].frame()->send_time_ns();
    EXPECT_GT(sent_at, message_root(recorded[i].message->bytes())->payload_as_Frame()->send_time_ns())
        << "frame " << i << " carries the recording's send time";
    EXPECT_LT(std::abs(static_cast<double>(received[i].receive_time_ns - sent_at)), 2e9)
        << "frame " << i << ": latency is not the network's";
    // Recordings keep times as integer nanoseconds (MCAP log time).
    EXPECT_NEAR(received[i].frame()->sim_time(), recorded[i].sim_time, 1e-9) << "frame " << i;
  }
  EXPECT_EQ(client.stats().sequence_gaps, 0u);
  client.stop();
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait_exit(5s), 0);
}

TEST(RecordReplay, SeekDeliversTheNearestFrameToThreeClients) {
  const std::string dir = scratch_dir();
  const std::string path = record_run(dir, "1");
  mcap::RecordingReader reader(path);
  ASSERT_GT(reader.frame_count(), 30u);
  const double target = 0.5037;  // between two frames: the nearest one must come
  const double expected = reader.frame_time(reader.seek(target));
  ASSERT_LT(std::fabs(expected - target), 1.0 / 120 + 1e-9);

  std::uint16_t port = 0;
  auto server = start_server({"--replay", path, "--paused", "--allow-control"}, port);
  ASSERT_NE(port, 0) << server->output();
  std::vector<std::unique_ptr<client::StreamClient>> clients;
  for (int i = 0; i < 3; ++i) {
    client::ClientOptions options;
    options.port = port;
    options.client_name = "viewer-" + std::to_string(i);
    options.reconnect.enabled = false;
    clients.push_back(std::make_unique<client::StreamClient>(options));
    clients.back()->start();
  }
  for (auto& c : clients) ASSERT_TRUE(c->wait_for_state(client::ClientState::streaming, 10s));
  // Paused, each has the first frame at once; taken here, so that what comes next is the seek's.
  for (auto& c : clients) {
    std::optional<client::ReceivedFrame> first;
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!first && std::chrono::steady_clock::now() < deadline) {
      first = c->latest_frame();
      if (!first) std::this_thread::sleep_for(2ms);
    }
    ASSERT_TRUE(first.has_value());
    EXPECT_NEAR(first->frame()->sim_time(), reader.frame_time(0), 1e-9);
  }
  const auto seek = clients[0]->send_control(wire::ControlAction::Seek, target);
  ASSERT_TRUE(clients[0]->wait_for_control_ack(seek, 5s).has_value());
  const auto step = clients[0]->send_control(wire::ControlAction::Step);
  const auto ack = clients[0]->wait_for_control_ack(step, 5s);
  ASSERT_TRUE(ack.has_value());
  EXPECT_TRUE(ack->paused);

  for (auto& c : clients) {
    std::optional<client::ReceivedFrame> frame;
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!frame && std::chrono::steady_clock::now() < deadline) {
      frame = c->latest_frame();
      if (!frame) std::this_thread::sleep_for(2ms);
    }
    ASSERT_TRUE(frame.has_value());
    EXPECT_NEAR(frame->frame()->sim_time(), expected, 1e-9);
  }
  for (auto& c : clients) c->stop();
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait_exit(5s), 0);
}

TEST(RecordReplay, ServerKilledWhileRecordingLeavesARecoverableFile) {
  const std::string dir = scratch_dir();
  const std::string path = dir + "/killed.mcap";
  std::uint16_t port = 0;
  auto server = start_server({"--scene", "seed_box", "--pace", "max", "--record", path,
                              "--record-chunk-bytes", "8192", "--record-compression", "lz4"},
                             port);
  ASSERT_NE(port, 0) << server->output();
  // Let it finish a few chunks, then pull the plug.
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < deadline &&
         (!std::filesystem::exists(path) || std::filesystem::file_size(path) < 40000)) {
    std::this_thread::sleep_for(20ms);
  }
  server->signal(SIGKILL);
  ASSERT_EQ(server->wait_exit(5s), -SIGKILL);

  // The unfinished file reads up to its last complete chunk.
  std::size_t readable = 0;
  {
    mcap::RecordingReader unfinished(path);
    readable = unfinished.frame_count();
    ASSERT_GT(readable, 10u);
    for (std::size_t i = 0; i < readable; ++i) (void)unfinished.read_frame(i);
  }
  const auto verify_before = run_program(FLUIDCAST_REC_EXE, {"verify", path}, 60s);
  EXPECT_NE(verify_before.exit_code, 0) << "an unfinished file is not a complete recording";

  const std::string recovered = dir + "/recovered.mcap";
  const auto recover = run_program(FLUIDCAST_REC_EXE, {"recover", path, recovered}, 60s);
  ASSERT_EQ(recover.exit_code, 0) << recover.output;
  const auto verify = run_program(FLUIDCAST_REC_EXE, {"verify", recovered}, 60s);
  EXPECT_EQ(verify.exit_code, 0) << verify.output;
  mcap::RecordingReader fixed(recovered);
  EXPECT_EQ(fixed.frame_count(), readable) << "no complete frame may be lost";
  // The frames are consecutive: nothing in the middle went missing.
  for (std::size_t i = 1; i < fixed.frame_count(); ++i) {
    const auto a = message_root(fixed.read_frame(i - 1).message->bytes())->payload_as_Frame()->sequence();
    const auto b = message_root(fixed.read_frame(i).message->bytes())->payload_as_Frame()->sequence();
    EXPECT_EQ(b, a + 1);
  }
}

// A crash loses at most one chunk: the real server recording with its defaults (lz4, 4 MiB chunks)
// but chunks of at most 0.5 simulated seconds (--record-chunk-seconds 0.5, half the default, so
// that a server ignoring the option fails), SIGKILLed 4 s into a real-time run. The killed file's
// chunks, read as a crashed reader finds them, each span at most 0.5 s of frames; `recover`
// brings back every frame up to the last the client received but at most 0.5 s plus the
// recorder's queue, each byte-identical to what the client received. (With size-only chunks the
// 100-particle scene's first 4 MiB chunk is minutes away, and nothing came back.)
TEST(RecordReplay, ServerKilledFourSecondsIntoARecordingLosesAtMostOneChunk) {
  constexpr double kChunkSeconds = 0.5;
  constexpr double kFramePeriod = 1.0 / 60;  // seed_box's frame rate
  constexpr std::uint64_t kRecorderQueueFrames = 16;  // FrameRecorderOptions::queue_frames
  const std::string dir = scratch_dir();
  const std::string path = dir + "/default.mcap";
  std::uint16_t port = 0;
  auto server = start_server({"--scene", "seed_box", "--record", path, "--record-chunk-seconds", "0.5"}, port);
  ASSERT_NE(port, 0) << server->output();
  auto client = make_client(port, "crash-witness");
  client.start();
  ASSERT_TRUE(client.wait_for_state(client::ClientState::streaming, 10s));
  std::map<std::uint64_t, SharedBuffer> received;
  const auto kill_at = std::chrono::steady_clock::now() + 4s;
  while (std::chrono::steady_clock::now() < kill_at) {
    if (auto frame = client.latest_frame())
      received[frame->sequence] = frame->buffer;
    else
      std::this_thread::sleep_for(1ms);
  }
  server->signal(SIGKILL);
  ASSERT_EQ(server->wait_exit(5s), -SIGKILL);
  client.stop();

  ASSERT_FALSE(received.empty());

  // The chunks the killed server finished, as a reader scanning the unfinished file finds them:
  // each spans at most kChunkSeconds of frames (log times are simulated times; a chunk ends once
  // a frame is kChunkSeconds past its first, and with frame times k / 60 in double precision the
  // frame exactly 0.5 s on may still get in, so a chunk holds up to 31 frames, 0.5 s apart).
  {
    const mcap::McapReader crashed(path);
    EXPECT_FALSE(crashed.has_summary()) << "SIGKILL leaves no summary";
    const auto& chunks = crashed.chunk_indexes();
    ASSERT_GE(chunks.size(), 4u) << "about 4 s of 0.5 s chunks, all but the open one on disk";
    const auto limit_ns = static_cast<std::uint64_t>(kChunkSeconds * 1e9);
    std::uint64_t previous_end = 0;
    for (std::size_t c = 0; c < chunks.size(); ++c) {
      const auto& chunk = chunks[c];
      ASSERT_GE(chunk.message_end_time, chunk.message_start_time) << "chunk " << c;
      EXPECT_LE(chunk.message_end_time - chunk.message_start_time, limit_ns)
          << "chunk " << c << " spans " << static_cast<double>(chunk.message_end_time - chunk.message_start_time) / 1e9
          << " s";
      if (c > 0) {
        // (>=: the first chunk, the scene alone, shares its time with the first frame's.)
        EXPECT_GE(chunk.message_start_time, previous_end) << "chunk " << c << " overlaps its predecessor";
        // Consecutive: the next chunk starts with the next frame, nothing in between.
        EXPECT_LE(chunk.message_start_time - previous_end, static_cast<std::uint64_t>(1.5 * kFramePeriod * 1e9))
            << "a gap before chunk " << c;
      }
      previous_end = chunk.message_end_time;
    }
  }

  const std::string recovered = dir + "/default-recovered.mcap";
  const auto recover = run_program(FLUIDCAST_REC_EXE, {"recover", path, recovered}, 60s);
  ASSERT_EQ(recover.exit_code, 0) << recover.output;
  mcap::RecordingReader reader(recovered);
  ASSERT_GT(reader.frame_count(), 0u);
  EXPECT_EQ(reader.scene_info().scene_name, "seed_box") << "the scene description comes back too";
  const double first = reader.frame_time(0), last = reader.frame_time(reader.frame_count() - 1);
  EXPECT_GE(last - first + kFramePeriod, 2.5) << reader.frame_count() << " frames recovered";
  // The loss: frames the client received after the last recovered one. At most an open chunk
  // (kChunkSeconds / kFramePeriod + 1 frames) and the recorder's queue; the server may have
  // simulated a few more that neither saw, which only makes this bound stricter.
  const auto last_recovered =
      message_root(reader.read_frame(reader.frame_count() - 1).message->bytes())->payload_as_Frame()->sequence();
  const std::uint64_t last_received = received.rbegin()->first;
  const auto chunk_frames = static_cast<std::uint64_t>(std::llround(kChunkSeconds / kFramePeriod)) + 1;
  EXPECT_LE(last_received, last_recovered + chunk_frames + kRecorderQueueFrames)
      << "received up to frame " << last_received << ", recovered up to " << last_recovered;
  std::printf("killed: %zu frames recovered up to sequence %llu, the client had %llu\n", reader.frame_count(),
              static_cast<unsigned long long>(last_recovered), static_cast<unsigned long long>(last_received));
  std::size_t compared = 0;
  for (std::size_t i = 0; i < reader.frame_count(); ++i) {
    const auto frame = reader.read_frame(i);
    const auto bytes = frame.message->bytes();
    const auto sequence = message_root(bytes)->payload_as_Frame()->sequence();
    const auto it = received.find(sequence);
    if (it == received.end()) continue;  // sent before the client was in, or skipped by its mailbox
    ++compared;
    const auto got = it->second->bytes();
    ASSERT_EQ(got.size(), bytes.size()) << "frame " << sequence;
    EXPECT_EQ(std::memcmp(got.data(), bytes.data(), bytes.size()), 0) << "frame " << sequence << " differs";
  }
  EXPECT_GE(compared, reader.frame_count() * 9 / 10) << "the client saw most recovered frames";
}

// The headless client's --record taps the stream itself: with the server sending 16x faster than
// real time (960 frames/s), far more than the render loop picks up, the recording holds every
// frame the client received, in sequence, not just the 20 it rendered. Checked against the
// client's own count: the first R recorded frames (R the frames it says it received) have exactly
// the sequence gaps it says the stream had (frames the server dropped for it: how many depends on
// the machine's load, so only their agreement is asserted); frames that came after its report and
// before the tap closed follow them.
TEST(RecordReplay, HeadlessRecordKeepsEveryReceivedFrameNotOnlyTheRenderedOnes) {
  const std::string dir = scratch_dir();
  std::uint16_t port = 0;
  auto server = start_server({"--scene", "seed_box", "--speed", "16"}, port);
  ASSERT_NE(port, 0) << server->output();
  const std::string path = dir + "/tap.mcap";
  const auto result = run_program(FLUIDCAST_HEADLESS_EXE,
                                  {"--connect", "127.0.0.1:" + std::to_string(port), "--frames", "20", "--record",
                                   path, "--width", "320", "--height", "240", "--grid", "64"},
                                  120s, headless_env());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  server->signal(SIGTERM);
  (void)server->wait_exit(5s);
  // "...; R received, D dropped by the server, ..." (headless_main.cpp's summary line).
  const auto number_before = [&](const std::string& label) -> std::optional<std::size_t> {
    const std::size_t at = result.output.find(label);
    if (at == std::string::npos || at == 0) return std::nullopt;
    std::size_t begin = at;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(result.output[begin - 1])) != 0) --begin;
    if (begin == at) return std::nullopt;
    return std::stoul(result.output.substr(begin, at - begin));
  };
  const auto received_count = number_before(" received, "), dropped_count = number_before(" dropped by the server");
  ASSERT_TRUE(received_count && dropped_count) << result.output;
  const std::size_t received = *received_count, dropped = *dropped_count;
  mcap::RecordingReader reader(path);
  ASSERT_GT(received, 20u) << "the stream delivered no more than the client rendered: " << result.output;
  ASSERT_GE(reader.frame_count(), received) << "the recording lost received frames";
  std::uint64_t previous = 0, missing = 0;
  for (std::size_t i = 0; i < reader.frame_count(); ++i) {
    const auto sequence = message_root(reader.read_frame(i).message->bytes())->payload_as_Frame()->sequence();
    if (i > 0) {
      ASSERT_GT(sequence, previous) << "recorded frame " << i;
      if (i < received) missing += sequence - previous - 1;
    }
    previous = sequence;
  }
  EXPECT_EQ(missing, dropped) << "gaps in the recording's first " << received << " frames";
}

TEST(RecordReplay, HeadlessRendersARecordingWithoutAServer) {
  const std::string dir = scratch_dir();
  const std::string path = record_run(dir, "0.5");
  const auto result = run_program(FLUIDCAST_HEADLESS_EXE,
                                  {"--replay", path, "--frames", "1000", "--every", "10", "--png-dir",
                                   dir + "/png", "--width", "160", "--height", "120", "--grid", "32"},
                                  120s, headless_env());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::size_t pngs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/png")) pngs += entry.path().extension() == ".png";
  EXPECT_EQ(pngs, 3u) << "30 frames, every 10th";
}

/// Every frame a client receives, with its arrival time, from the I/O thread's tap.
struct FrameLog {
  std::mutex mutex;
  std::vector<std::pair<std::int64_t, double>> frames;  // receive time (ns), sim time
  void attach(client::StreamClient& client) {
    client.set_frame_tap([this](const client::ReceivedFrame& f, const SceneInfoData&) {
      const std::lock_guard lock(mutex);
      frames.emplace_back(f.receive_time_ns, f.frame()->sim_time());
    });
  }
  std::vector<std::pair<std::int64_t, double>> snapshot() {
    const std::lock_guard lock(mutex);
    return frames;
  }
};

/// Times the simulated time went back (a loop's wrap) in `frames`.
int wraps(const std::vector<std::pair<std::int64_t, double>>& frames) {
  int n = 0;
  for (std::size_t k = 1; k < frames.size(); ++k) n += frames[k].second < frames[k - 1].second ? 1 : 0;
  return n;
}

// A looping replay server keeps every client fed across its wraps: two clients each see three full
// loops, with no gap between frames longer than two frame intervals. (Before, every frame after the
// first wrap carried a recorded sequence below the last one sent and was dropped as old.)
TEST(RecordReplay, LoopingReplayFeedsTwoClientsThroughThreeLoops) {
  const std::string dir = scratch_dir();
  const std::string path = record_run(dir, "0.5");
  mcap::RecordingReader reader(path);
  ASSERT_EQ(reader.frame_count(), 30u);
  const double speed = 0.25;  // 15 frames/s: two intervals are 133 ms
  const double interval_ns = 1e9 / 60 / speed;
  std::uint16_t port = 0;
  auto server = start_server({"--replay", path, "--loop", "--speed", "0.25"}, port);
  ASSERT_NE(port, 0) << server->output();
  auto a = make_client(port, "loop-a"), b = make_client(port, "loop-b");
  FrameLog log_a, log_b;
  log_a.attach(a);
  log_b.attach(b);
  a.start();
  b.start();
  const auto deadline = std::chrono::steady_clock::now() + 40s;
  while (std::chrono::steady_clock::now() < deadline &&
         (wraps(log_a.snapshot()) < 4 || wraps(log_b.snapshot()) < 4))
    std::this_thread::sleep_for(20ms);
  a.stop();
  b.stop();
  for (auto* log : {&log_a, &log_b}) {
    const auto frames = log->snapshot();
    // Four wraps: the loop the client joined in, then three full ones.
    EXPECT_GE(wraps(frames), 4) << frames.size() << " frames\n" << server->output();
    double worst = 0;
    for (std::size_t k = 1; k < frames.size(); ++k)
      worst = std::max(worst, static_cast<double>(frames[k].first - frames[k - 1].first));
    EXPECT_LE(worst, 2 * interval_ns) << "longest gap " << worst / 1e6 << " ms";
    EXPECT_GE(frames.size(), 3 * reader.frame_count());
  }
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait_exit(5s), 0);
}

// Twenty seeks back and forth while the replay plays: after each, both clients get a frame near the
// asked time within 0.5 s (a seek back used to stop the stream for good).
TEST(RecordReplay, SeeksBothWaysKeepEveryClientFed) {
  const std::string dir = scratch_dir();
  const std::string path = record_run(dir, "2");
  std::uint16_t port = 0;
  auto server = start_server({"--replay", path, "--allow-control"}, port);
  ASSERT_NE(port, 0) << server->output();
  auto control = make_client(port, "seeker"), other = make_client(port, "watcher");
  FrameLog log_control, log_other;
  log_control.attach(control);
  log_other.attach(other);
  control.start();
  other.start();
  ASSERT_TRUE(control.wait_for_state(client::ClientState::streaming, 10s));
  ASSERT_TRUE(other.wait_for_state(client::ClientState::streaming, 10s));
  std::mt19937 random(20261224);
  std::uniform_real_distribution<double> when(0.0, 0.8);  // + at most 1 s of play < the 2 s recording
  int backward = 0;
  double last_target = 1.0;
  for (int k = 0; k < 20; ++k) {
    const double target = when(random);
    backward += target < last_target ? 1 : 0;
    last_target = target;
    const auto asked = std::chrono::steady_clock::now();
    const std::int64_t asked_ns = wall_clock_ns();
    const auto id = control.send_control(wire::ControlAction::Seek, target);
    ASSERT_TRUE(control.wait_for_control_ack(id, 5s).has_value()) << "seek " << k;
    for (auto* log : {&log_control, &log_other}) {
      bool fed = false;
      while (!fed && std::chrono::steady_clock::now() - asked < 500ms) {
        for (const auto& [at, t] : log->snapshot())
          fed = fed || (at > asked_ns && std::abs(t - target) < 0.1);
        if (!fed) std::this_thread::sleep_for(5ms);
      }
      EXPECT_TRUE(fed) << "seek " << k << " to " << target << ": no frame near it within 0.5 s";
    }
  }
  EXPECT_GE(backward, 5) << "the seeks must go back as well as forth";
  control.stop();
  other.stop();
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait_exit(5s), 0);
}

/// The child of `parent` running `program` (xvfb-run's children: Xvfb and the viewer), or -1.
pid_t child_of(pid_t parent, const std::string& program) {
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    // pid (comm) state ppid ...: the command may hold spaces, so read from its closing ')'.
    const auto close = text.rfind(')');
    if (close == std::string::npos) continue;
    char state = 0;
    int ppid = 0;
    if (std::sscanf(text.c_str() + close + 1, " %c %d", &state, &ppid) != 2 || ppid != parent) continue;
    std::error_code ec;
    if (std::filesystem::read_symlink(entry.path() / "exe", ec).filename() == program)
      return static_cast<pid_t>(std::stoi(name));
  }
  return -1;
}

// The seeks of the test above under the real client programs: a viewer window (under xvfb-run)
// and a headless process, each recording what it receives (--record), while a third client seeks
// 20 times at random, back and forth. Their recordings then show, for every seek, a frame near
// its target that arrived within 0.5 s of the request.
TEST(RecordReplay, SeeksUnderARealViewerAndHeadlessClientFeedBoth) {
  const std::string dir = scratch_dir();
  const std::string path = record_run(dir, "2");
  std::uint16_t port = 0;
  auto server = start_server({"--replay", path, "--allow-control", "--loop"}, port);
  ASSERT_NE(port, 0) << server->output();
  const std::string endpoint = "127.0.0.1:" + std::to_string(port);
  ChildProcess viewer("/usr/bin/xvfb-run",
                      {"-a", "-s", "-screen 0 1024x768x24", FLUIDCAST_VIEWER_EXE, "--connect", endpoint, "--record",
                       dir + "/viewer.mcap", "--width", "320", "--height", "240", "--grid", "32"},
                      viewer_env());
  ChildProcess headless(FLUIDCAST_HEADLESS_EXE,
                        {"--connect", endpoint, "--frames", "1000000", "--record", dir + "/headless.mcap", "--width",
                         "160", "--height", "120", "--grid", "32", "--timeout", "120"},
                        headless_env());
  ASSERT_TRUE(viewer.wait_for_output("connected to", 60s)) << viewer.output();
  ASSERT_TRUE(headless.wait_for_output("connected to", 60s)) << headless.output();
  auto control = make_client(port, "seeker");
  control.start();
  ASSERT_TRUE(control.wait_for_state(client::ClientState::streaming, 10s));
  std::mt19937 random(20261225);
  std::uniform_real_distribution<double> when(0.0, 0.8);  // + 0.6 s of play < the 2 s recording
  std::vector<std::pair<std::int64_t, double>> seeks;     // asked at (ns), target
  int backward = 0;
  for (int k = 0; k < 20; ++k) {
    const double target = when(random);
    backward += !seeks.empty() && target < seeks.back().second ? 1 : 0;
    seeks.emplace_back(wall_clock_ns(), target);
    const auto id = control.send_control(wire::ControlAction::Seek, target);
    ASSERT_TRUE(control.wait_for_control_ack(id, 5s).has_value()) << "seek " << k;
    std::this_thread::sleep_for(600ms);
  }
  EXPECT_GE(backward, 5) << "the seeks must go back as well as forth";
  control.stop();

  // SIGTERM ends both at their next turn, the taps closed as at a normal end.
  const pid_t viewer_pid = child_of(viewer.pid(), std::filesystem::path(FLUIDCAST_VIEWER_EXE).filename());
  ASSERT_GT(viewer_pid, 0) << "no viewer under xvfb-run";
  ASSERT_EQ(::kill(viewer_pid, SIGTERM), 0);
  EXPECT_EQ(viewer.wait_exit(30s), 0) << viewer.output();
  headless.signal(SIGTERM);
  EXPECT_EQ(headless.wait_exit(30s), 0) << headless.output();
  for (const char* name : {"viewer", "headless"}) {
    const auto verified = mcap::verify_mcap(dir + "/" + name + ".mcap");
    EXPECT_TRUE(verified.ok() && verified.closed) << name << ": the tap was not closed cleanly";
    mcap::RecordingReader reader(dir + "/" + name + ".mcap");
    std::vector<std::pair<std::int64_t, double>> received;
    for (std::size_t i = 0; i < reader.frame_count(); ++i) {
      const auto frame = reader.read_frame(i);
      received.emplace_back(frame.wall_ns, frame.sim_time);
    }
    for (std::size_t k = 0; k < seeks.size(); ++k) {
      const auto [asked_ns, target] = seeks[k];
      const bool fed = std::any_of(received.begin(), received.end(), [&](const auto& f) {
        return f.first > asked_ns && f.first < asked_ns + 500'000'000 && std::abs(f.second - target) < 0.1;
      });
      EXPECT_TRUE(fed) << name << ", seek " << k << " to " << target << ": no frame near it within 0.5 s";
    }
  }
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait_exit(5s), 0);
}

// --paused: the first frame comes at once (the client has the scene and a picture, and control);
// nothing more until Resume over the wire, then the replay plays on from there.
TEST(RecordReplay, PausedReplaySendsItsFirstFrameAndResumesOverTheWire) {
  const std::string dir = scratch_dir();
  const std::string path = record_run(dir, "1");
  std::uint16_t port = 0;
  auto server = start_server({"--replay", path, "--paused", "--allow-control"}, port);
  ASSERT_NE(port, 0) << server->output();
  auto client = make_client(port, "paused");
  FrameLog log;
  log.attach(client);
  client.start();
  ASSERT_TRUE(client.wait_for_state(client::ClientState::streaming, 10s));
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (log.snapshot().empty() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  ASSERT_EQ(log.snapshot().size(), 1u) << "a paused replay sends its first frame at once";
  EXPECT_NEAR(log.snapshot()[0].second, mcap::RecordingReader(path).frame_time(0), 1e-9);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(log.snapshot().size(), 1u) << "paused: nothing more";
  const auto id = client.send_control(wire::ControlAction::Resume);
  const auto ack = client.wait_for_control_ack(id, 5s);
  ASSERT_TRUE(ack.has_value());
  EXPECT_FALSE(ack->paused);
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (log.snapshot().size() < 20 && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(10ms);
  const auto frames = log.snapshot();
  ASSERT_GE(frames.size(), 20u);
  for (std::size_t k = 1; k < frames.size(); ++k) EXPECT_GT(frames[k].second, frames[k - 1].second) << "frame " << k;
  client.stop();
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait_exit(5s), 0);
}

/// A 1 s recording in `dir` with 16 KiB chunks (several) and one byte flipped in a middle chunk.
std::string damaged_recording(const std::string& dir) {
  const std::string path = record_run(dir, "1");
  const auto chunks = mcap::McapReader(path).chunk_indexes();
  EXPECT_GE(chunks.size(), 4u);
  if (chunks.size() >= 4) flip_byte_in(path, chunks.at(chunks.size() / 2));
  return path;
}

// Both clients on a recording with one flipped byte in a middle chunk: no abort; the frames that
// read back are shown, the damaged ones skipped with a warning naming the file, and the run ends
// with exit status 4 and the file named (before: "terminate called ... McapError", status 134).
TEST(RecordReplay, BothClientsOnADamagedRecordingSkipTheDamageAndExitWithTheFileNamed) {
  const std::string dir = scratch_dir();
  const std::string path = damaged_recording(dir);
  const auto headless = run_program(FLUIDCAST_HEADLESS_EXE,
                                    {"--replay", path, "--frames", "1000", "--every", "20", "--png-dir", dir + "/png",
                                     "--width", "160", "--height", "120", "--grid", "32"},
                                    120s, headless_env());
  EXPECT_EQ(headless.exit_code, 4) << headless.output;
  EXPECT_EQ(headless.output.find("terminate called"), std::string::npos) << headless.output;
  EXPECT_NE(headless.output.find("skipped frames"), std::string::npos) << headless.output;
  EXPECT_NE(headless.output.find(path), std::string::npos) << "the file is named\n" << headless.output;
  std::size_t pngs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/png")) pngs += entry.path().extension() == ".png";
  EXPECT_GE(pngs, 2u) << "the frames before and after the damage are rendered";

  const std::vector<std::string> env = viewer_env();
  const auto viewer = run_program("/usr/bin/xvfb-run",
                                  {"-a", "-s", "-screen 0 1024x768x24", FLUIDCAST_VIEWER_EXE, "--replay", path,
                                   "--frames", "100000", "--grid", "32", "--width", "320", "--height", "240",
                                   "--screenshot", dir + "/end.png"},
                                  120s, env);
  EXPECT_EQ(viewer.exit_code, 4) << viewer.output;
  EXPECT_EQ(viewer.output.find("terminate called"), std::string::npos) << viewer.output;
  EXPECT_NE(viewer.output.find(path), std::string::npos) << "the file is named\n" << viewer.output;
}

// A paced replay (the viewer's) that is too slow for its frames jumps over those past due; when
// it jumps over a damaged chunk it still reads that chunk once and says the frames are lost, as
// it does where it reads (a viewer under load skipped a damaged chunk in silence and exited 0).
TEST(RecordReplay, APacedReplayThatJumpsOverADamagedChunkSaysSo) {
  const std::string dir = scratch_dir();
  const std::string path = damaged_recording(dir);
  client::ReplayFrameSource source(path, /*paced=*/true);
  auto first = source.poll();
  ASSERT_TRUE(first && first->frame != nullptr);
  std::this_thread::sleep_for(1200ms);  // the whole 1 s recording is past due now
  auto last = source.poll();
  ASSERT_TRUE(last && last->frame != nullptr);
  EXPECT_EQ(last->index, mcap::RecordingReader(path).frame_count() - 1) << "it jumped to the newest frame due";
  const auto report = source.report();
  EXPECT_GT(report.frames_unreadable, 0u) << "the damaged chunk it jumped over";
  EXPECT_GT(report.frames_skipped, 0u) << "the readable frames it jumped over";
  client::FrameSourceOptions options;
  options.replay = path;
  EXPECT_FALSE(client::all_frames_readable(report, options)) << "the client's exit status 4";
}

/// Resident memory of process `pid` in kB (VmRSS), 0 when unreadable.
long resident_kb(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  return 0;
}

// The soak (a measurement, run by hand; docs/performance/record.md): a looping replay server,
// four clients, a seek every 5 s, one client not taking frames for 30 s; every client that takes
// frames gets them throughout, and the server's resident memory at the end is within 10 % of its
// figure after the first minute. FLUIDCAST_SOAK_SECONDS sets the length (default 600).
TEST(RecordReplay, DISABLED_SoakLoopingReplayWithSeeksFourClients) {
  const char* env = std::getenv("FLUIDCAST_SOAK_SECONDS");
  const double seconds = env != nullptr ? std::atof(env) : 600.0;
  const std::string dir = scratch_dir();
  const std::string path = record_run(dir, "2");
  ChildProcess server(FLUIDCAST_SERVER_EXE, {"--replay", path, "--loop", "--allow-control", "--port", "0",
                                             "--stats-interval", "3600"});
  const auto found = server.wait_for_output("listening on 127.0.0.1:", 30s);
  ASSERT_TRUE(found.has_value()) << server.output();
  const auto port = static_cast<std::uint16_t>(std::strtoul(found->c_str(), nullptr, 10));
  std::vector<std::unique_ptr<client::StreamClient>> clients;
  std::vector<std::unique_ptr<FrameLog>> logs;
  for (int i = 0; i < 4; ++i) {
    client::ClientOptions options;
    options.port = port;
    options.client_name = "soak-" + std::to_string(i);
    options.reconnect.enabled = false;
    clients.push_back(std::make_unique<client::StreamClient>(options));
    logs.push_back(std::make_unique<FrameLog>());
    logs.back()->attach(*clients.back());
    clients.back()->start();
  }
  for (auto& c : clients) ASSERT_TRUE(c->wait_for_state(client::ClientState::streaming, 10s));
  std::mt19937 random(7);
  std::uniform_real_distribution<double> when(0.0, 1.9);
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  long rss_minute = 0, rss_max = 0;
  std::size_t taken[4] = {};
  double worst_gap[4] = {};
  double next_seek = 5;
  std::size_t seeks = 0;
  while (elapsed() < seconds) {
    const double t = elapsed();
    // Client 3 takes no frames from 60 s to 90 s (a viewer paused on its own), the others poll.
    for (int i = 0; i < 4; ++i)
      if (i != 3 || t < 60 || t > 90)
        while (clients[static_cast<std::size_t>(i)]->latest_frame()) ++taken[i];
    if (t >= next_seek) {
      (void)clients[0]->send_control(wire::ControlAction::Seek, when(random));
      ++seeks;
      next_seek += 5;
    }
    const long rss = resident_kb(server.pid());
    rss_max = std::max(rss_max, rss);
    if (rss_minute == 0 && t >= 60) rss_minute = rss;
    std::this_thread::sleep_for(20ms);
  }
  const long rss_end = resident_kb(server.pid());
  for (int i = 0; i < 4; ++i) {
    const auto frames = logs[static_cast<std::size_t>(i)]->snapshot();
    for (std::size_t k = 1; k < frames.size(); ++k)
      worst_gap[i] = std::max(worst_gap[i], static_cast<double>(frames[k].first - frames[k - 1].first) / 1e9);
    std::printf("client %d: %zu frames received, %zu taken, longest gap %.3f s\n", i, frames.size(), taken[i],
                worst_gap[i]);
    EXPECT_LT(worst_gap[i], 1.0) << "client " << i << " went without frames";
  }
  std::printf("server RSS: %ld kB after the first minute, %ld kB at the end (%.2f %%), %ld kB at most; %zu seeks "
              "over %.0f s\n", rss_minute, rss_end, rss_minute > 0 ? 100.0 * static_cast<double>(rss_end - rss_minute) / static_cast<double>(rss_minute) : 0.0,
              rss_max, seeks, seconds);
  if (seconds >= 120) {
    EXPECT_LE(std::abs(rss_end - rss_minute), rss_minute / 10);
  }
  for (auto& c : clients) c->stop();
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait_exit(5s), 0);
}

}  // namespace
}  // namespace fluidcast::testing
