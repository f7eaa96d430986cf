#include "sources/live_source.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>
#include <utility>

namespace fluidcast::sources {

std::string describe_events(const sph::Solver::FrameStats& stats) {
  std::vector<std::string> parts;
  const auto add = [&](std::uint64_t n, const char* one, const char* many) {
    if (n > 0) parts.push_back(fmt::format("{} {}", n, n == 1 ? one : many));
  };
  add(stats.repairs.speed_limited, "speed cut to the speed limit", "speeds cut to the speed limit");
  add(stats.repairs.non_finite, "NaN or infinite particle repaired", "NaN or infinite particles repaired");
  add(stats.repairs.positions_clamped, "position put back into the domain by the bouncing box",
      "positions put back into the domain by the bouncing box");
  add(static_cast<std::uint64_t>(stats.unconverged_solves), "DFSPH solve stopped at its iteration limit",
      "DFSPH solves stopped at their iteration limit");
  return fmt::format("{}", fmt::join(parts, ", "));
}

LiveSource::LiveSource(scene::Scene scene, LiveSourceOptions options)
    : scene_(std::move(scene)), options_(options), solver_(scene_, options.threads) {
  info_ = scene::scene_info(scene_, solver_.size());
  info_.encoding = options_.encoding;
  info_.source = wire::Source::Live;
  counters_.solver = solver_.solver_kind() == scene::SolverKind::Dfsph ? "dfsph" : "wcsph";
  counters_.threads = solver_.threads_in_use();
  counters_.max_threads = solver_.thread_tuner() ? solver_.thread_tuner()->max_threads() : counters_.threads;
  counters_.threads_adaptive = solver_.thread_tuner() != nullptr;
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
    counters_.viscosity_iterations += static_cast<std::uint64_t>(s.viscosity_iterations);
    counters_.error_limited_steps += static_cast<std::uint64_t>(s.error_limited_steps);
    counters_.unconverged_solves += static_cast<std::uint64_t>(s.unconverged_solves);
    counters_.speed_limited += s.repairs.speed_limited;
    counters_.non_finite += s.repairs.non_finite;
    counters_.positions_clamped += s.repairs.positions_clamped;
    counters_.compression_sum += s.mean_compression;
    if (const auto* tuner = solver_.thread_tuner()) {
      if (tuner->switches() != counters_.thread_switches)
        spdlog::info("solver threads: now {} of {} (measured {})", tuner->chosen(), tuner->max_threads(),
                     tuner->last_comparison());
      counters_.thread_switches = tuner->switches();
      counters_.thread_comparison = tuner->last_comparison();
    }
    counters_.threads = solver_.threads_in_use();
  }
  const auto& stats = solver_.last_frame_stats();
  if (options_.strict && stats.eventful())
    throw std::runtime_error(fmt::format("--strict: frame {} (t = {:.4f} s) had {}; stopping instead of streaming it",
                                         solver_.frame_index(), solver_.time(), describe_events(stats)));
  const auto saturate = [](std::uint64_t v) {
    return static_cast<std::uint32_t>(std::min<std::uint64_t>(v, std::numeric_limits<std::uint32_t>::max()));
  };
  return encode(request, wire::FrameRepairs(saturate(stats.repairs.speed_limited), saturate(stats.repairs.non_finite),
                                            saturate(stats.repairs.positions_clamped),
                                            saturate(static_cast<std::uint64_t>(stats.unconverged_solves))));
}

std::optional<net::EncodedFrame> LiveSource::initial_frame(const net::FrameRequest& request) {
  if (solver_.frame_index() != 0) return std::nullopt;
  return encode(request, wire::FrameRepairs{});
}

net::EncodedFrame LiveSource::encode(const net::FrameRequest& request, const wire::FrameRepairs& repairs) {
  const auto started = std::chrono::steady_clock::now();
  FrameHeader header{request.sequence, solver_.time(), 0, repairs};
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
