#include "protocol/messages.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>

namespace fluidcast {

namespace {

using flatbuffers::FlatBufferBuilder;

SharedBuffer finish(FlatBufferBuilder& fbb, wire::Payload type, flatbuffers::Offset<void> payload) {
  const auto message = wire::CreateMessage(fbb, type, payload);
  wire::FinishSizePrefixedMessageBuffer(fbb, message);
  return std::make_shared<const Buffer>(fbb.Release());
}

wire::Box to_wire(const Box3f& b) {
  return wire::Box(wire::Vec3(b.min.x, b.min.y, b.min.z), wire::Vec3(b.max.x, b.max.y, b.max.z));
}

flatbuffers::Offset<wire::SceneInfo> build_scene_info(FlatBufferBuilder& fbb,
                                                      const SceneInfoData& s) {
  const auto name = fbb.CreateString(s.scene_name);
  std::vector<flatbuffers::Offset<wire::ObstacleMesh>> meshes;
  for (const auto& m : s.obstacles)
    meshes.push_back(wire::CreateObstacleMesh(fbb, fbb.CreateVector(m.positions), fbb.CreateVector(m.indices)));
  const auto obstacles = meshes.empty() ? 0 : fbb.CreateVector(meshes);
  flatbuffers::Offset<wire::FluidLook> material = 0;
  if (s.material) {
    const wire::Vec3 colour(s.material->colour.x, s.material->colour.y, s.material->colour.z);
    material = wire::CreateFluidLook(fbb, fbb.CreateString(s.material->name), &colour, s.material->reflectivity,
                                     s.material->absorption);
  }
  const wire::Box domain = to_wire(s.domain);
  wire::SceneInfoBuilder b(fbb);
  b.add_domain(&domain);
  b.add_particle_count(s.particle_count);
  b.add_particle_radius(s.particle_radius);
  b.add_field_function(s.field_function);
  b.add_iso_level(s.iso_level);
  b.add_frame_rate(s.frame_rate);
  b.add_scene_name(name);
  b.add_source(s.source);
  b.add_encoding(s.encoding);
  b.add_field_radius_scale(s.field_radius_scale);
  b.add_start_time(s.start_time);
  b.add_end_time(s.end_time);
  b.add_control_allowed(s.control_allowed);
  if (!meshes.empty()) b.add_obstacles(obstacles);
  if (s.material) b.add_material(material);
  return b.Finish();
}

// Quantisation of one axis to 16 bits, with the scale computed once per frame.
struct Q16Axis {
  float lo, scale;
  Q16Axis(float min, float max) : lo(min), scale(max > min ? 65535.0f / (max - min) : 0.0f) {}
  std::uint16_t operator()(float v) const {
    const float t = (v - lo) * scale + 0.5f;
    // NaN fails both comparisons and lands on 0, like values below the box.
    if (!(t >= 1.0f)) return 0;
    if (t >= 65535.0f) return 65535;
    return static_cast<std::uint16_t>(t);
  }
};

// Writes the particles of one frame straight into the builder (no intermediate copy), calling
// `at(i)` for particle i's (x, y, z, radius).
template <class At>
SharedBuffer build_frame(const FrameHeader& header, std::size_t n, At at,
                         const FrameEncoding& enc, std::span<const float> speed) {
  // Reserve the whole message at once: one allocation per frame.
  const std::size_t per = enc.encoding == wire::Encoding::Q16 ? 8 : 16;
  FlatBufferBuilder fbb(n * (per + (enc.include_speed ? 4 : 0)) + 256);
  flatbuffers::Offset<flatbuffers::Vector<float>> speed_vec;
  if (enc.include_speed && !speed.empty()) speed_vec = fbb.CreateVector(speed.data(), speed.size());

  flatbuffers::Offset<flatbuffers::Vector<const wire::Particle*>> f32;
  flatbuffers::Offset<flatbuffers::Vector<const wire::ParticleQ16*>> q16;
  float radius_scale = 0;
  if (enc.encoding == wire::Encoding::Q16) {
    for (std::size_t i = 0; i < n; ++i) radius_scale = std::max(radius_scale, at(i)[3]);
    wire::ParticleQ16* out = nullptr;
    q16 = fbb.CreateUninitializedVectorOfStructs(n, &out);
    // One scale per axis, hoisted out of the loop: the hot loop is multiply-add-clamp.
    const Box3f& b = enc.q16_box;
    const Q16Axis ax(b.min.x, b.max.x), ay(b.min.y, b.max.y), az(b.min.z, b.max.z), ar(0.0f, radius_scale);
    for (std::size_t i = 0; i < n; ++i) {
      const auto p = at(i);
      out[i] = wire::ParticleQ16(ax(p[0]), ay(p[1]), az(p[2]), ar(p[3]));
    }
  } else {
    wire::Particle* out = nullptr;
    f32 = fbb.CreateUninitializedVectorOfStructs(n, &out);
    for (std::size_t i = 0; i < n; ++i) {
      const auto p = at(i);
      out[i] = wire::Particle(p[0], p[1], p[2], p[3]);
    }
  }
  const wire::Box box = to_wire(enc.q16_box);
  wire::FrameBuilder b(fbb);
  b.add_sequence(header.sequence);
  b.add_sim_time(header.sim_time);
  b.add_send_time_ns(header.send_time_ns != 0 ? header.send_time_ns : wall_clock_ns());
  if (enc.encoding == wire::Encoding::Q16) {
    b.add_particles_q16(q16);
    b.add_q16_radius_scale(radius_scale);
    b.add_q16_box(&box);
  } else {
    b.add_particles(f32);
  }
  if (!speed_vec.IsNull()) b.add_speed(speed_vec);
  if (any_repairs(header.repairs)) b.add_repairs(&header.repairs);
  return finish(fbb, wire::Payload::Frame, b.Finish().Union());
}

}  // namespace

std::int64_t wall_clock_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

SharedBuffer encode_hello(const HelloData& h) {
  FlatBufferBuilder fbb(256);
  const auto name = fbb.CreateString(h.client_name);
  const auto token = h.token.empty() ? flatbuffers::Offset<flatbuffers::String>{}
                                     : fbb.CreateString(h.token);
  const auto hello = wire::CreateHello(fbb, h.protocol_version, name, h.want_frames,
                                       static_cast<wire::Extras>(h.want_extras), token);
  return finish(fbb, wire::Payload::Hello, hello.Union());
}

SharedBuffer encode_welcome(std::string_view server_name, const SceneInfoData& scene,
                            std::uint32_t protocol_version) {
  FlatBufferBuilder fbb(512);
  const auto name = fbb.CreateString(server_name.data(), server_name.size());
  const auto info = build_scene_info(fbb, scene);
  const auto welcome = wire::CreateWelcome(fbb, protocol_version, name, info);
  return finish(fbb, wire::Payload::Welcome, welcome.Union());
}

SharedBuffer encode_scene_info(const SceneInfoData& scene) {
  FlatBufferBuilder fbb(512);
  const auto info = build_scene_info(fbb, scene);
  return finish(fbb, wire::Payload::SceneInfo, info.Union());
}

SharedBuffer encode_frame(const FrameHeader& header, const ParticleView& v,
                          const FrameEncoding& encoding) {
  const bool per_particle_radius = !v.radii.empty();
  return build_frame(
      header, v.size(),
      [&](std::size_t i) {
        return std::array<float, 4>{v.x[i], v.y[i], v.z[i],
                                    per_particle_radius ? v.radii[i] : v.radius};
      },
      encoding, v.speed);
}

SharedBuffer encode_frame(const FrameHeader& header, std::span<const wire::Particle> particles,
                          const FrameEncoding& encoding, std::span<const float> speed) {
  return build_frame(
      header, particles.size(),
      [&](std::size_t i) {
        const auto& p = particles[i];
        return std::array<float, 4>{p.x(), p.y(), p.z(), p.radius()};
      },
      encoding, speed);
}

SharedBuffer encode_control(wire::ControlAction action, double seek_time,
                            std::uint32_t request_id, double speed) {
  FlatBufferBuilder fbb(128);
  const auto control = wire::CreateControl(fbb, action, seek_time, request_id, speed);
  return finish(fbb, wire::Payload::Control, control.Union());
}

SharedBuffer encode_control_ack(std::uint32_t request_id, wire::ControlAction action,
                                double sim_time, bool paused, double speed) {
  FlatBufferBuilder fbb(128);
  const auto ack = wire::CreateControlAck(fbb, request_id, action, sim_time, paused, speed);
  return finish(fbb, wire::Payload::ControlAck, ack.Union());
}

SharedBuffer encode_error(wire::ErrorCode code, std::string_view message) {
  FlatBufferBuilder fbb(256);
  const auto text = fbb.CreateString(message.data(), message.size());
  const auto error = wire::CreateError(fbb, code, text);
  return finish(fbb, wire::Payload::Error, error.Union());
}

SharedBuffer encode_bye(std::string_view reason) {
  FlatBufferBuilder fbb(128);
  const auto text = fbb.CreateString(reason.data(), reason.size());
  const auto bye = wire::CreateBye(fbb, text);
  return finish(fbb, wire::Payload::Bye, bye.Union());
}

HelloData to_hello_data(const wire::Hello& h) {
  HelloData out;
  out.protocol_version = h.protocol_version();
  if (h.client_name() != nullptr) out.client_name = h.client_name()->str();
  out.want_frames = h.want_frames();
  out.want_extras = static_cast<std::uint32_t>(h.want_extras());
  if (h.token() != nullptr) out.token = h.token()->str();
  return out;
}

Box3f to_box3f(const wire::Box& b) {
  return Box3f{{b.min().x(), b.min().y(), b.min().z()}, {b.max().x(), b.max().y(), b.max().z()}};
}

SceneInfoData to_scene_info_data(const wire::SceneInfo& s) {
  SceneInfoData out;
  if (s.domain() != nullptr) out.domain = to_box3f(*s.domain());
  out.particle_count = s.particle_count();
  out.particle_radius = s.particle_radius();
  out.field_function = s.field_function();
  out.iso_level = s.iso_level();
  out.frame_rate = s.frame_rate();
  if (s.scene_name() != nullptr) out.scene_name = s.scene_name()->str();
  out.source = s.source();
  out.encoding = s.encoding();
  out.field_radius_scale = s.field_radius_scale();
  out.start_time = s.start_time();
  out.end_time = s.end_time();
  out.control_allowed = s.control_allowed();
  if (s.obstacles() != nullptr) {
    for (const auto* m : *s.obstacles()) {
      if (m == nullptr || m->positions() == nullptr || m->indices() == nullptr) continue;
      ObstacleMeshData mesh;
      mesh.positions.assign(m->positions()->begin(), m->positions()->end());
      mesh.indices.assign(m->indices()->begin(), m->indices()->end());
      const std::size_t vertices = mesh.positions.size() / 3;
      const bool sizes = mesh.positions.size() % 3 == 0 && mesh.indices.size() % 3 == 0 && !mesh.indices.empty();
      const bool finite = std::all_of(mesh.positions.begin(), mesh.positions.end(), [](float v) { return std::isfinite(v); });
      const bool in_range =
          std::all_of(mesh.indices.begin(), mesh.indices.end(), [&](std::uint32_t i) { return i < vertices; });
      if (sizes && finite && in_range) out.obstacles.push_back(std::move(mesh));
    }
  }
  if (const auto* m = s.material(); m != nullptr) {
    FluidLookData look;
    const auto clamped = [](float v, float lo, float hi, float fallback) {
      return std::isnan(v) ? fallback : std::clamp(v, lo, hi);
    };
    if (m->name() != nullptr) look.name = m->name()->str();
    if (const auto* c = m->colour(); c != nullptr)
      look.colour = {clamped(c->x(), 0, 1, look.colour.x), clamped(c->y(), 0, 1, look.colour.y),
                     clamped(c->z(), 0, 1, look.colour.z)};
    look.reflectivity = clamped(m->reflectivity(), 0, 1, 0);
    look.absorption = clamped(m->absorption(), 0, 1e6f, look.absorption);
    out.material = look;
  }
  return out;
}

std::uint16_t quantize_q16(float value, float lo, float hi) { return Q16Axis(lo, hi)(value); }

float dequantize_q16(std::uint16_t q, float lo, float hi) {
  return lo + (hi - lo) * (static_cast<float>(q) / 65535.0f);
}

std::size_t particle_count(const wire::Frame& frame) {
  if (frame.particles() != nullptr) return frame.particles()->size();
  if (frame.particles_q16() != nullptr) return frame.particles_q16()->size();
  return 0;
}

void decode_particles(const wire::Frame& frame, std::vector<wire::Particle>& out) {
  if (const auto* f32 = frame.particles(); f32 != nullptr) {
    out.resize(f32->size());
    if (!out.empty()) std::memcpy(static_cast<void*>(out.data()), f32->data(), out.size() * sizeof(wire::Particle));
    return;
  }
  const auto* q16 = frame.particles_q16();
  if (q16 == nullptr) {
    out.clear();
    return;
  }
  const Box3f box = frame.q16_box() != nullptr ? to_box3f(*frame.q16_box()) : Box3f{};
  const float rs = frame.q16_radius_scale();
  out.resize(q16->size());
  for (flatbuffers::uoffset_t i = 0; i < q16->size(); ++i) {
    const auto* p = q16->Get(i);
    out[i] = wire::Particle(dequantize_q16(p->x(), box.min.x, box.max.x),
                            dequantize_q16(p->y(), box.min.y, box.max.y),
                            dequantize_q16(p->z(), box.min.z, box.max.z),
                            dequantize_q16(p->w(), 0.0f, rs));
  }
}

std::string_view payload_name(wire::Payload type) {
  const char* name = wire::EnumNamePayload(type);
  return name != nullptr && *name != '\0' ? std::string_view(name) : std::string_view("unknown");
}

SharedBuffer with_send_time(const SharedBuffer& frame_message, std::int64_t send_time_ns) {
  if (!frame_message || frame_message->size() <= kSizePrefixBytes) return frame_message;
  const auto source = frame_message->bytes();
  std::vector<std::uint8_t> bytes(source.begin(), source.end());
  auto* message = flatbuffers::GetMutableRoot<wire::Message>(bytes.data() + kSizePrefixBytes);
  if (message == nullptr || message->payload_type() != wire::Payload::Frame) return frame_message;
  // The copy is ours: the Frame table's scalar is written in place, as flatc's --gen-mutable
  // accessors do (a generated table is its flatbuffers::Table, inherited privately).
  const wire::Frame* frame = message->payload_as_Frame();
  if (frame == nullptr) return frame_message;
  auto* table = reinterpret_cast<flatbuffers::Table*>(const_cast<wire::Frame*>(frame));
  if (!table->SetField<std::int64_t>(wire::Frame::VT_SEND_TIME_NS, send_time_ns, 0)) return frame_message;
  return std::make_shared<const Buffer>(std::move(bytes));
}

}  // namespace fluidcast
