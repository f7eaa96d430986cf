#pragma once
/// How a fluidcast recording lays out its MCAP content (docs/recording-format.md): one schema,
/// two channels, one metadata record; message log time = simulated time, publish time = wall time.

#include <cmath>
#include <cstdint>
#include <string_view>

namespace fluidcast::mcap {

/// MCAP Header profile of every fluidcast recording.
inline constexpr std::string_view kRecordingProfile = "fluidcast";
/// Schema record: the FlatBuffers root table's full name, encoding, data = fluidcast.bfbs.
inline constexpr std::string_view kMessageSchemaName = "fluidcast.wire.Message";
inline constexpr std::string_view kFlatbufferEncoding = "flatbuffer";
/// One Message{Frame} per simulation output, data = the FlatBuffer without its size prefix.
inline constexpr std::string_view kFramesTopic = "/frames";
/// One Message{SceneInfo}, before the first frame.
inline constexpr std::string_view kSceneTopic = "/scene";
/// Metadata record name holding the scene info as strings.
inline constexpr std::string_view kSceneMetadataName = "scene";

/// Simulated seconds -> MCAP log time (ns); negative and non-finite times map to 0.
[[nodiscard]] inline std::uint64_t sim_time_to_ns(double seconds) {
  if (!(seconds > 0) || !std::isfinite(seconds)) return 0;
  return static_cast<std::uint64_t>(std::llround(seconds * 1e9));
}
/// MCAP log time (ns) -> simulated seconds.
[[nodiscard]] inline double ns_to_sim_time(std::uint64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace fluidcast::mcap
