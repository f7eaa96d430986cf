// libFuzzer target: the clients' replay path on any bytes. A recording (the input, written to a
// file, as the viewer and the headless client open one) is opened and indexed, then every frame
// is read, verified and decoded as a local replay shows it. McapError is the one expected answer
// to damage (the clients skip such frames and say so); any other exception, crash, hang or
// sanitizer report is a bug. Built with the `fuzz` preset.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "mcap/mcap_error.hpp"
#include "mcap/recording_reader.hpp"
#include "protocol/message_parser.hpp"
#include "protocol/messages.hpp"

namespace {
const std::string& scratch_path() {
  static const std::string path = "/tmp/fuzz_recording_reader." + std::to_string(::getpid()) + ".mcap";
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::FILE* f = std::fopen(scratch_path().c_str(), "wb");
    if (f == nullptr) return 0;
    if (size > 0) (void)std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  // Bounded like a client would be on a hostile file, but small enough for the fuzzer's memory.
  const fluidcast::mcap::ReaderLimits limits{1u << 20, 16u << 20};
  try {
    fluidcast::mcap::RecordingReader reader(scratch_path(), limits);
    (void)reader.scene_info();
    (void)reader.start_time();
    (void)reader.end_time();
    std::vector<fluidcast::wire::Particle> particles;
    for (std::size_t i = 0; i < reader.frame_count(); ++i) {
      (void)reader.frame_time(i);
      try {
        const auto frame = reader.read_frame(i);
        const auto* message = fluidcast::message_root(frame.message->bytes());
        if (const auto* f = message->payload_as_Frame()) fluidcast::decode_particles(*f, particles);
      } catch (const fluidcast::mcap::McapError&) {
        // a damaged frame: skipped, as the clients do
      }
    }
    (void)reader.seek(0.5);
  } catch (const fluidcast::mcap::McapError&) {
    // not a readable recording: the clients say so and exit
  }
  return 0;
}
