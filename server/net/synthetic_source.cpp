#include "net/synthetic_source.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace fluidcast::net {

namespace {
constexpr double kTwoPi = 6.283185307179586;

}  // namespace

// Per-particle angular frequencies and phases: distinct, deterministic, bounded.
SyntheticSource::Path SyntheticSource::path_of(std::size_t index) {
  const double i = static_cast<double>(index);
  return {0.5 + 0.013 * std::fmod(i, 37.0), 0.7 + 0.011 * std::fmod(i, 41.0),
          0.3 + 0.017 * std::fmod(i, 29.0), kTwoPi * std::fmod(i * 0.618034, 1.0),
          kTwoPi * std::fmod(i * 0.414214, 1.0), kTwoPi * std::fmod(i * 0.732051, 1.0)};
}

SyntheticSource::SyntheticSource(SyntheticOptions options) : options_(options) {
  if (options_.particle_count == 0) throw std::invalid_argument("synthetic scene needs >= 1 particle");
  if (!(options_.frame_rate > 0)) throw std::invalid_argument("synthetic scene needs frame_rate > 0");
  x_.resize(options_.particle_count);
  y_.resize(options_.particle_count);
  z_.resize(options_.particle_count);
  speed_.resize(options_.particle_count);
  paths_.reserve(options_.particle_count);
  for (std::size_t i = 0; i < options_.particle_count; ++i) paths_.push_back(path_of(i));
}

SceneInfoData SyntheticSource::scene_info() const {
  SceneInfoData info;
  info.domain = Box3f{{0, 0, 0}, {1, 1, 1}};
  info.particle_count = static_cast<std::uint32_t>(options_.particle_count);
  info.particle_radius = options_.particle_radius;
  info.frame_rate = options_.frame_rate;
  info.scene_name = "synthetic:" + std::to_string(options_.particle_count);
  info.encoding = options_.encoding;
  return info;
}

Vec3f SyntheticSource::position(std::size_t index, double t) { return position_on(path_of(index), t); }

Vec3f SyntheticSource::position_on(const Path& p, double t) {
  // Amplitude 0.4 around the centre keeps every particle inside [0.1, 0.9]^3.
  return {static_cast<float>(0.5 + 0.4 * std::sin(p.wx * t + p.px)),
          static_cast<float>(0.5 + 0.4 * std::sin(p.wy * t + p.py)),
          static_cast<float>(0.5 + 0.4 * std::sin(p.wz * t + p.pz))};
}

float SyntheticSource::speed(std::size_t index, double t) {
  const Path p = path_of(index);
  const double vx = 0.4 * p.wx * std::cos(p.wx * t + p.px);
  const double vy = 0.4 * p.wy * std::cos(p.wy * t + p.py);
  const double vz = 0.4 * p.wz * std::cos(p.wz * t + p.pz);
  return static_cast<float>(std::sqrt(vx * vx + vy * vy + vz * vz));
}

void SyntheticSource::fill(double t) {
  for (std::size_t i = 0; i < x_.size(); ++i) {
    const Vec3f p = position_on(paths_[i], t);
    x_[i] = p.x;
    y_[i] = p.y;
    z_[i] = p.z;
  }
}

EncodedFrame SyntheticSource::next_frame(const FrameRequest& request) {
  ++frames_since_reset_;
  sim_time_ = static_cast<double>(frames_since_reset_) / static_cast<double>(options_.frame_rate);
  fill(sim_time_);
  const auto started = std::chrono::steady_clock::now();
  EncodedFrame frame;
  frame.sequence = request.sequence;
  frame.sim_time = sim_time_;
  const FrameHeader header{request.sequence, sim_time_, 0};
  ParticleView view{x_, y_, z_, options_.particle_radius, {}, {}};
  FrameEncoding encoding{options_.encoding, scene_info().domain, false};
  frame.plain = encode_frame(header, view, encoding);
  if (request.with_speed) {
    for (std::size_t i = 0; i < speed_.size(); ++i) speed_[i] = speed(i, sim_time_);
    view.speed = speed_;
    encoding.include_speed = true;
    frame.with_speed = encode_frame(header, view, encoding);
  }
  frame.encode_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return frame;
}

void SyntheticSource::reset() {
  frames_since_reset_ = 0;
  sim_time_ = 0;
}

bool SyntheticSource::seek(double sim_time) {
  if (!(sim_time >= 0)) return false;
  frames_since_reset_ =
      static_cast<std::uint64_t>(std::llround(sim_time * static_cast<double>(options_.frame_rate)));
  sim_time_ = static_cast<double>(frames_since_reset_) / static_cast<double>(options_.frame_rate);
  return true;
}

std::size_t SyntheticSource::parse_scene_name(const std::string& scene) {
  constexpr std::string_view prefix = "synthetic:";
  if (scene.rfind(prefix, 0) != 0) return 0;
  const std::string count = scene.substr(prefix.size());
  std::size_t used = 0;
  unsigned long long n = 0;
  try {
    n = std::stoull(count, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != count.size() || count.empty() || n == 0 || n > 50'000'000ULL)
    throw std::invalid_argument("scene '" + scene +
                                "': expected synthetic:N with N a particle count from 1 to 50000000");
  return static_cast<std::size_t>(n);
}

}  // namespace fluidcast::net
