#include "sources/live_source.hpp"

#include <chrono>
#include <utility>

namespace fluidcast::sources {

LiveSource::LiveSource(scene::Scene scene, LiveSourceOptions options)
    : scene_(std::move(scene)), options_(options), solver_(scene_, options.threads) {
  info_ = scene::scene_info(scene_, solver_.size());
  info_.encoding = options_.encoding;
  info_.source = wire::Source::Live;
  counters_.solver = solver_.solver_kind() == scene::SolverKind::Dfsph ? "dfsph" : "wcsph";
}

std::optional<net::SolverCounters> LiveSource::solver_counters() const {
  const std::lock_guard lock(counters_mutex_);
  return counters_;
}

net::EncodedFrame LiveSource::next_frame(const net::FrameRequest& request) {
  solver_.advance_frame();
  {
    // Cumulative across resets, so that the stats' differences stay non-negative.
    const auto& s = solver_.last_frame_stats();
    const std::lock_guard lock(counters_mutex_);
    ++counters_.frames;
    counters_.substeps += static_cast<std::uint64_t>(s.substeps);
    counters_.density_iterations += static_cast<std::uint64_t>(s.density_iterations);
    counters_.divergence_iterations += static_cast<std::uint64_t>(s.divergence_iterations);
    counters_.unconverged_solves += static_cast<std::uint64_t>(s.unconverged_solves);
    counters_.positions_clamped += s.positions_clamped;
    counters_.compression_sum += s.mean_compression;
  }
  const auto started = std::chrono::steady_clock::now();
  FrameHeader header{request.sequence, solver_.time(), 0};
  FrameEncoding encoding{options_.encoding, info_.domain, false};
  ParticleView view{solver_.x(), solver_.y(), solver_.z(), info_.particle_radius, {}, {}};

  net::EncodedFrame frame;
  frame.sequence = request.sequence;
  frame.sim_time = solver_.time();
  frame.plain = encode_frame(header, view, encoding);
  if (request.with_speed) {
    speeds_.resize(solver_.size());
    solver_.speeds(speeds_);
    view.speed = speeds_;
    encoding.include_speed = true;
    frame.with_speed = encode_frame(header, view, encoding);
  }
  frame.encode_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return frame;
}

}  // namespace fluidcast::sources
