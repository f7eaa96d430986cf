// Real processes, real files: a recorder killed with SIGKILL mid-run leaves a file that reads up
// to its last complete chunk; `fluidcast-rec recover` makes a file `verify` accepts without losing a
// complete frame; a flipped byte is located by `verify` while `info` still works; `cut` keeps a
// time range.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "mcap/mcap_error.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/recording_reader.hpp"
#include "protocol/message_parser.hpp"
#include "child_process.hpp"
#include "damage.hpp"

namespace fluidcast {
namespace {

const std::string kRec = std::string(FLUIDCAST_BINARY_DIR) + "/server/fluidcast-rec";
const std::string kRecorder = std::string(FLUIDCAST_BINARY_DIR) + "/tests/mcap/fluidcast-test-recorder";

std::filesystem::path scratch(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test-scratch" / (std::string(info->test_suite_name()) + "_" + info->name());
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir / name);
  return dir / name;
}

struct ProcessResult {
  int status = -1;
  std::string output;
};

/// Runs a program to completion (no shell; killed after two minutes so a hang fails the test).
ProcessResult run(const std::string& program, std::vector<std::string> args) {
  const auto r = testing::run_program(program, std::move(args), std::chrono::minutes(2));
  return {r.exit_code, r.output};
}

std::uint64_t frame_sequence(const mcap::RecordedFrame& f) {
  return message_root(f.message->bytes())->payload_as_Frame()->sequence();
}

/// Starts the recorder process, waits until it has finished `chunks` chunks, kills it.
std::filesystem::path killed_recording(const std::string& compression, std::size_t chunks) {
  const auto path = scratch("killed_" + compression + ".mcap");
  testing::ChildProcess recorder(kRecorder, {path.string(), "--frames", "0", "--keep-going", "--particles", "2000",
                                             "--chunk-bytes", "65536", "--compression", compression});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  std::size_t seen = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      seen = mcap::McapReader(path).chunk_indexes().size();
    } catch (const mcap::McapError&) {
      continue;  // not even a header yet
    }
    if (seen >= chunks) break;
  }
  recorder.signal(SIGKILL);
  EXPECT_EQ(recorder.wait_exit(std::chrono::seconds(10)), -SIGKILL)
      << "the recorder ended before it was killed: " << recorder.output();
  EXPECT_GE(seen, chunks) << "the recorder did not write " << chunks << " chunks in time";
  return path;
}

class KilledRecorder : public ::testing::TestWithParam<std::string> {};

TEST_P(KilledRecorder, RecoverKeepsEveryCompleteFrameAndVerifyAcceptsIt) {
  const auto killed = killed_recording(GetParam(), 4);
  mcap::RecordingReader damaged(killed);
  EXPECT_FALSE(damaged.mcap().has_summary());
  const std::size_t n = damaged.frame_count();
  ASSERT_GE(n, 6u);  // 4 chunks of ~2 frames of 32 KB
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(frame_sequence(damaged.read_frame(i)), i) << "a complete frame was lost";

  const ProcessResult verify_killed = run(kRec, {"verify", killed.string()});
  EXPECT_EQ(verify_killed.status, 1) << verify_killed.output;
  EXPECT_NE(verify_killed.output.find("not closed"), std::string::npos) << verify_killed.output;
  const ProcessResult info = run(kRec, {"info", killed.string()});
  EXPECT_EQ(info.status, 0) << info.output;
  EXPECT_NE(info.output.find("NOT closed"), std::string::npos) << info.output;

  const auto recovered = scratch("recovered.mcap");
  const ProcessResult recover = run(kRec, {"recover", killed.string(), recovered.string()});
  ASSERT_EQ(recover.status, 0) << recover.output;
  const ProcessResult verify = run(kRec, {"verify", recovered.string()});
  EXPECT_EQ(verify.status, 0) << verify.output;
  EXPECT_NE(verify.output.find("OK"), std::string::npos);

  mcap::RecordingReader fixed(recovered);
  EXPECT_TRUE(fixed.mcap().has_summary());
  ASSERT_EQ(fixed.frame_count(), n);
  EXPECT_EQ(fixed.scene_info(), damaged.scene_info());
  for (std::size_t i = 0; i < n; ++i) {
    const auto a = fixed.read_frame(i), b = damaged.read_frame(i);
    const auto x = a.message->bytes(), y = b.message->bytes();
    ASSERT_TRUE(std::equal(x.begin(), x.end(), y.begin(), y.end())) << i;
    EXPECT_EQ(a.wall_ns, b.wall_ns);
    EXPECT_DOUBLE_EQ(a.sim_time, b.sim_time);
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, KilledRecorder, ::testing::Values("none", "lz4", "zstd"));

std::filesystem::path complete_recording(const std::string& name, std::size_t frames) {
  const auto path = scratch(name);
  const ProcessResult r = run(kRecorder, {path.string(), "--frames", std::to_string(frames), "--particles", "1000", "--chunk-bytes", "40000"});
  EXPECT_EQ(r.status, 0) << r.output;
  return path;
}

TEST(RecCli, FlippedByteIsLocatedByVerifyAndInfoStillWorks) {
  const auto path = complete_recording("flip.mcap", 20);
  EXPECT_EQ(run(kRec, {"verify", path.string()}).status, 0);
  const mcap::ChunkIndex victim = mcap::McapReader(path).chunk_indexes().at(2);
  fluidcast::testing::flip_byte_in(path, victim);
  const ProcessResult verify = run(kRec, {"verify", path.string()});
  EXPECT_EQ(verify.status, 1);
  EXPECT_NE(verify.output.find("Chunk at offset " + std::to_string(victim.chunk_start_offset)), std::string::npos) << verify.output;
  const ProcessResult info = run(kRec, {"info", path.string()});
  EXPECT_EQ(info.status, 0) << info.output;
  EXPECT_NE(info.output.find("frames:      20"), std::string::npos) << info.output;
}

TEST(RecCli, CutKeepsExactlyTheFramesInTheRange) {
  const auto path = complete_recording("full.mcap", 30);  // frame i at i/60 s
  const auto cut = scratch("cut.mcap");
  const ProcessResult r = run(kRec, {"cut", path.string(), cut.string(), "--start", "0.1", "--end", "0.25", "--compression", "lz4"});
  ASSERT_EQ(r.status, 0) << r.output;
  mcap::RecordingReader reader(cut);
  // 0.1 s = frame 6, 0.25 s = frame 15
  ASSERT_EQ(reader.frame_count(), 10u);
  EXPECT_EQ(frame_sequence(reader.read_frame(0)), 6u);
  EXPECT_EQ(frame_sequence(reader.read_frame(9)), 15u);
  EXPECT_EQ(reader.mcap().chunk_indexes().front().compression, "lz4");
  EXPECT_EQ(run(kRec, {"verify", cut.string()}).status, 0);
}

// `cut` of a range the recording does not reach writes nothing and fails, naming both ranges.
TEST(RecCli, CutOutsideTheRecordingFailsNamingItsRange) {
  const auto path = complete_recording("short.mcap", 30);  // 0 .. 0.483 s
  const ProcessResult r = run(kRec, {"cut", path.string(), scratch("none.mcap").string(), "--start", "5", "--end", "6"});
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("no frame between 5 s and 6 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the recording holds 0"), std::string::npos) << r.output;
}

// `recover` on one flipped byte: the damaged chunk is reported once, with the frames it held, not
// once per frame (it said the same CRC warning 61 times).
TEST(RecCli, RecoverReportsEachDamagedChunkOnce) {
  const auto path = complete_recording("flip2.mcap", 40);
  const mcap::ChunkIndex victim = mcap::McapReader(path).chunk_indexes().at(2);
  fluidcast::testing::flip_byte_in(path, victim);
  const ProcessResult r = run(kRec, {"recover", path.string(), scratch("recovered.mcap").string()});
  EXPECT_EQ(r.status, 0) << r.output;
  std::size_t mentions = 0;
  for (std::size_t at = r.output.find("CRC mismatch"); at != std::string::npos; at = r.output.find("CRC mismatch", at + 1))
    ++mentions;
  EXPECT_EQ(mentions, 1u) << r.output;
  EXPECT_NE(r.output.find("skipped)"), std::string::npos) << r.output;
}

TEST(RecCli, BadInputGetsAClearErrorAndExitStatus) {
  const auto missing = scratch("missing.mcap");
  const ProcessResult r = run(kRec, {"info", missing.string()});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("cannot open"), std::string::npos) << r.output;
  const auto junk = scratch("junk.mcap");
  std::ofstream(junk) << "this is not an mcap file at all";
  const ProcessResult v = run(kRec, {"verify", junk.string()});
  EXPECT_EQ(v.status, 1);
  EXPECT_NE(v.output.find("wrong magic"), std::string::npos) << v.output;
  EXPECT_NE(run(kRec, {"frobnicate", "x"}).status, 0);
}

}  // namespace
}  // namespace fluidcast
