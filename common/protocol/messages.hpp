#pragma once
/// Builds every fluidcast message once into a shared immutable buffer, and turns received
/// tables back into plain structs. Socket-free; the layout is in docs/protocol.md.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/buffer.hpp"
#include "fluidcast/fluidcast_generated.h"
#include "protocol/protocol.hpp"

namespace fluidcast {

/// A point or extent in metres.
struct Vec3f {
  float x = 0, y = 0, z = 0;
  friend bool operator==(const Vec3f&, const Vec3f&) = default;
};

/// An axis-aligned box in metres.
struct Box3f {
  Vec3f min;
  Vec3f max{1, 1, 1};
  friend bool operator==(const Box3f&, const Box3f&) = default;
};

/// What the client asks for in its first message.
struct HelloData {
  std::uint32_t protocol_version = kProtocolVersion;
  std::string client_name;
  bool want_frames = true;
  /// wire::Extras bit flags.
  std::uint32_t want_extras = 0;
  std::string token;
  friend bool operator==(const HelloData&, const HelloData&) = default;
};

/// A static obstacle's surface (wire::ObstacleMesh): x, y, z per vertex, three indices per
/// triangle.
struct ObstacleMeshData {
  std::vector<float> positions;
  std::vector<std::uint32_t> indices;
  friend bool operator==(const ObstacleMeshData&, const ObstacleMeshData&) = default;
};

/// The fluid's look (wire::FluidLook).
struct FluidLookData {
  std::string name;
  Vec3f colour{0.16f, 0.46f, 0.86f};
  /// Schlick's R0 in [0, 1].
  float reflectivity = 0.0f;
  /// Beer-Lambert absorption, 1/m.
  float absorption = 50.0f;
  friend bool operator==(const FluidLookData&, const FluidLookData&) = default;
};

/// Everything a client needs to render a stream (wire::SceneInfo as a plain struct).
struct SceneInfoData {
  Box3f domain;
  std::uint32_t particle_count = 0;
  float particle_radius = 0.01f;
  wire::FieldFunction field_function = wire::FieldFunction::Compact;
  float iso_level = 0.25f;
  float frame_rate = 60.0f;
  std::string scene_name;
  wire::Source source = wire::Source::Live;
  wire::Encoding encoding = wire::Encoding::F32;
  float field_radius_scale = 1.41421356f;
  double start_time = 0;
  double end_time = 0;
  bool control_allowed = false;
  /// Obstacles to draw. A mesh whose sizes or indices do not fit together, or whose positions
  /// are not finite, is left out when decoding (a peer's mistake must not reach the GPU).
  std::vector<ObstacleMeshData> obstacles;
  /// The fluid's look; absent: the viewer's defaults. Decoding clamps a peer's values into range
  /// (colour and reflectivity to [0, 1], absorption to [0, 1e6] 1/m; NaN to the defaults).
  std::optional<FluidLookData> material;
  friend bool operator==(const SceneInfoData&, const SceneInfoData&) = default;
};

/// A ControlAck as plain data: the producer's answer to a control request (request_id 0: a
/// change no request asked for, such as a local replay pausing at its end).
struct ControlAckData {
  std::uint32_t request_id = 0;
  wire::ControlAction action = wire::ControlAction::Pause;
  /// Simulated time after the action.
  double sim_time = 0;
  bool paused = false;
  /// Pacing speed after the action.
  double speed = 1;
};

/// Particle positions as the solver holds them (structure of arrays), borrowed for encoding.
struct ParticleView {
  std::span<const float> x, y, z;
  /// One radius for all particles, or per particle when `radii` is not empty.
  float radius = 0.01f;
  std::span<const float> radii;
  /// Optional per-particle speed (m/s), sent only when `include_speed` is set.
  std::span<const float> speed;
  [[nodiscard]] std::size_t size() const { return x.size(); }
};

/// How a frame is written on the wire.
struct FrameEncoding {
  wire::Encoding encoding = wire::Encoding::F32;
  /// Box the q16 positions are relative to (the scene's domain).
  Box3f q16_box;
  bool include_speed = false;
};

struct FrameHeader {
  std::uint64_t sequence = 0;
  double sim_time = 0;
  /// Wall clock at encoding, ns since the Unix epoch; 0 means "now".
  std::int64_t send_time_ns = 0;
  /// The frame's stability events; written to the wire only when some count is non-zero.
  wire::FrameRepairs repairs{};
};

/// True when `r` holds any event.
[[nodiscard]] inline bool any_repairs(const wire::FrameRepairs& r) {
  return r.speed_limited() != 0 || r.non_finite() != 0 || r.positions_clamped() != 0 ||
         r.unconverged_solves() != 0;
}

/// Wall clock, nanoseconds since the Unix epoch.
[[nodiscard]] std::int64_t wall_clock_ns();

/// A copy of an encoded Frame message (size prefix + FlatBuffer, already verified) with its
/// send_time_ns set to `send_time_ns`, every other byte unchanged: a replay sends recorded frames
/// stamped with the time it sends them, so that a client's latency is the network's and not the
/// recording's age. The message itself (shared, not copied) when it is not a Frame or stores no
/// send time.
[[nodiscard]] SharedBuffer with_send_time(const SharedBuffer& frame_message, std::int64_t send_time_ns);

[[nodiscard]] SharedBuffer encode_hello(const HelloData& hello);
[[nodiscard]] SharedBuffer encode_welcome(std::string_view server_name, const SceneInfoData& scene,
                                          std::uint32_t protocol_version = kProtocolVersion);
[[nodiscard]] SharedBuffer encode_scene_info(const SceneInfoData& scene);
[[nodiscard]] SharedBuffer encode_frame(const FrameHeader& header, const ParticleView& particles,
                                        const FrameEncoding& encoding = {});
/// Encodes already interleaved particles (replays, tests).
[[nodiscard]] SharedBuffer encode_frame(const FrameHeader& header,
                                        std::span<const wire::Particle> particles,
                                        const FrameEncoding& encoding = {},
                                        std::span<const float> speed = {});
[[nodiscard]] SharedBuffer encode_control(wire::ControlAction action, double seek_time = 0,
                                          std::uint32_t request_id = 0, double speed = 0);
[[nodiscard]] SharedBuffer encode_control_ack(std::uint32_t request_id, wire::ControlAction action,
                                              double sim_time, bool paused, double speed = 1);
[[nodiscard]] SharedBuffer encode_error(wire::ErrorCode code, std::string_view message);
[[nodiscard]] SharedBuffer encode_bye(std::string_view reason);

[[nodiscard]] HelloData to_hello_data(const wire::Hello& hello);
[[nodiscard]] SceneInfoData to_scene_info_data(const wire::SceneInfo& scene);
[[nodiscard]] Box3f to_box3f(const wire::Box& box);

/// Quantises one coordinate to 16 bits relative to [lo, hi]; values outside are clamped.
[[nodiscard]] std::uint16_t quantize_q16(float value, float lo, float hi);
[[nodiscard]] float dequantize_q16(std::uint16_t q, float lo, float hi);

/// The frame's particles as float32, whatever its encoding (q16 is dequantised). Writes into
/// `out` (resized) so a render loop can reuse its storage.
void decode_particles(const wire::Frame& frame, std::vector<wire::Particle>& out);

/// Number of particles in a frame, whatever its encoding.
[[nodiscard]] std::size_t particle_count(const wire::Frame& frame);

/// The name of a payload type for messages and logs ("Hello", "Frame", ...).
[[nodiscard]] std::string_view payload_name(wire::Payload type);

}  // namespace fluidcast
