// Record a live run with the real server, replay it with the real server to real clients:
// frames arrive byte-identical, in order, with the recorded times; seeking delivers the frame
// nearest the asked time to every client; a recording server killed with SIGKILL leaves a file
// that `fluidcast-rec recover` turns into one `verify` accepts, with no complete frame lost.
#include <gtest/gtest.h>

#include <signal.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <thread>

#include "e2e_support.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/recording_reader.hpp"
#include "net/stream_client.hpp"
#include "protocol/message_parser.hpp"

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
  (void)client.send_control(wire::ControlAction::Resume);

  std::vector<client::ReceivedFrame> received;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (received.size() < recorded.size() && std::chrono::steady_clock::now() < deadline) {
    if (auto frame = client.latest_frame()) {
      received.push_back(std::move(*frame));
    } else {
      std::this_thread::sleep_for(1ms);
    }
  }
  ASSERT_EQ(received.size(), recorded.size()) << server->output();
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    const auto sent = recorded[i].message->bytes();
    const auto got = received[i].buffer->bytes();
    ASSERT_EQ(got.size(), sent.size()) << "frame " << i;
    EXPECT_EQ(std::memcmp(got.data(), sent.data(), sent.size()), 0) << "frame " << i << " differs";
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
// real time (960 frames/s), far more than the render loop picks up, the recording still holds
// every frame the client received, in sequence, not just the 20 it rendered.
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
  mcap::RecordingReader reader(path);
  ASSERT_GT(reader.frame_count(), 40u) << "only the rendered frames were recorded";
  std::size_t consecutive = 0;
  std::uint64_t previous = 0;
  for (std::size_t i = 0; i < reader.frame_count(); ++i) {
    const auto sequence = message_root(reader.read_frame(i).message->bytes())->payload_as_Frame()->sequence();
    if (i > 0) {
      EXPECT_GT(sequence, previous);
      consecutive += sequence == previous + 1 ? 1 : 0;
    }
    previous = sequence;
  }
  // Gaps can only be frames the server dropped for a slow client; the tap itself skips none.
  EXPECT_GE(consecutive, (reader.frame_count() - 1) * 9 / 10);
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

}  // namespace
}  // namespace fluidcast::testing
