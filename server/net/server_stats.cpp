#include "net/server_stats.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <stdexcept>

namespace fluidcast::net {

ServerStats::ServerStats(const FrameLoop& loop, const StreamServer& server,
                         const std::string& json_path, const FrameSource* source)
    : loop_(loop),
      server_(server),
      json_path_(json_path),
      last_time_(std::chrono::steady_clock::now()),
      last_loop_(loop.counters()),
      last_server_(server.counters()),
      source_(source) {
  if (source_ != nullptr) last_solver_ = source_->solver_counters().value_or(SolverCounters{});
  if (!json_path.empty()) {
    json_ = std::make_unique<std::ofstream>(json_path, std::ios::app);
    if (!*json_) throw std::runtime_error("--stats-json '" + json_path + "': cannot be opened for appending");
  }
}

StatsInterval ServerStats::sample() {
  const auto now = std::chrono::steady_clock::now();
  const FrameLoopCounters loop = loop_.counters();
  const StreamServerCounters server = server_.counters();
  StatsInterval s;
  s.wall_seconds = std::chrono::duration<double>(now - last_time_).count();
  const double dt = std::max(1e-9, s.wall_seconds);
  const auto frames = static_cast<double>(loop.frames - last_loop_.frames);
  s.sim_time = loop.sim_time;
  s.steps_per_second = frames / dt;
  s.real_time_factor = (loop.sim_advanced - last_loop_.sim_advanced) / dt;
  s.frames_out_per_second = static_cast<double>(server.frames_sent - last_server_.frames_sent) / dt;
  s.megabytes_per_second = static_cast<double>(server.bytes_sent - last_server_.bytes_sent) / dt / 1e6;
  s.encode_ms_per_frame =
      frames > 0 ? (loop.encode_seconds - last_loop_.encode_seconds) / frames * 1e3 : 0;
  s.clients = server.clients;
  s.drops = server.frames_dropped - last_server_.frames_dropped;
  s.drops_total = server.frames_dropped;
  s.paused = loop.paused;
  if (source_ != nullptr) {
    if (const auto c = source_->solver_counters()) {
      s.solver = c->solver;
      s.threads = c->threads;
      s.max_threads = c->max_threads;
      s.threads_adaptive = c->threads_adaptive;
      s.thread_comparison = c->thread_comparison;
      const auto frames_run = static_cast<double>(c->frames - last_solver_.frames);
      const auto substeps = static_cast<double>(c->substeps - last_solver_.substeps);
      s.steps_per_frame = frames_run > 0 ? substeps / frames_run : 0;
      s.density_iterations = substeps > 0 ? static_cast<double>(c->density_iterations - last_solver_.density_iterations) / substeps : 0;
      s.divergence_iterations =
          substeps > 0 ? static_cast<double>(c->divergence_iterations - last_solver_.divergence_iterations) / substeps : 0;
      s.viscosity_iterations =
          substeps > 0 ? static_cast<double>(c->viscosity_iterations - last_solver_.viscosity_iterations) / substeps : 0;
      s.density_error_percent = frames_run > 0 ? 100 * (c->compression_sum - last_solver_.compression_sum) / frames_run : 0;
      s.unconverged_solves = c->unconverged_solves - last_solver_.unconverged_solves;
      s.error_limited_steps = c->error_limited_steps - last_solver_.error_limited_steps;
      s.unconverged_total = c->unconverged_solves;
      s.speed_limited = c->speed_limited - last_solver_.speed_limited;
      s.non_finite = c->non_finite - last_solver_.non_finite;
      s.positions_clamped = c->positions_clamped - last_solver_.positions_clamped;
      s.speed_limited_total = c->speed_limited;
      s.non_finite_total = c->non_finite;
      s.positions_clamped_total = c->positions_clamped;
      last_solver_ = *c;
    }
  }
  last_time_ = now;
  last_loop_ = loop;
  last_server_ = server;
  return s;
}

std::string ServerStats::format_line(const StatsInterval& s) {
  std::string solver;
  if (s.solver == "dfsph")
    solver = fmt::format(", dfsph {:.1f} steps/frame{}, {:.2f} density + {:.2f} divergence{} iterations/step, "
                         "density error {:.4f} %, unconverged solves {}",
                         s.steps_per_frame,
                         s.error_limited_steps > 0 ? fmt::format(" ({} shortened by the density error)", s.error_limited_steps)
                                                   : "",
                         s.density_iterations, s.divergence_iterations,
                         s.viscosity_iterations > 0 ? fmt::format(" + {:.2f} viscosity", s.viscosity_iterations) : "",
                         s.density_error_percent, s.unconverged_solves);
  else if (!s.solver.empty())
    solver = fmt::format(", {} {:.1f} steps/frame, density error {:.4f} %", s.solver, s.steps_per_frame,
                         s.density_error_percent);
  if (!s.solver.empty())
    solver += fmt::format(", repairs: speed-limited {}, NaN {}, wall clamps {}", s.speed_limited, s.non_finite,
                          s.positions_clamped);
  if (s.threads_adaptive)
    solver += fmt::format(", threads {} of {} (adaptive{})", s.threads, s.max_threads,
                          s.thread_comparison.empty() ? "" : "; measured " + s.thread_comparison);
  else if (s.threads > 0)
    solver += fmt::format(", threads {}", s.threads);
  return fmt::format(
      "sim t={:.2f}s{}, frames simulated/s {:.1f}, real-time x{:.2f}{}, encode {:.2f} ms/frame, frames out/s "
      "{:.1f}, clients {}, {:.2f} MB/s, drops {} (total {}){}",
      s.sim_time, s.paused ? " (paused)" : "", s.steps_per_second, s.real_time_factor,
      !s.paused && s.real_time_factor < 0.95 ? " (cannot keep real time)" : "",
      s.encode_ms_per_frame, s.frames_out_per_second, s.clients, s.megabytes_per_second, s.drops,
      s.drops_total, solver);
}

std::string ServerStats::to_json_line(const StatsInterval& s) {
  nlohmann::json j = {{"wall_seconds", s.wall_seconds},
                            {"sim_time", s.sim_time},
                            {"steps_per_second", s.steps_per_second},
                            {"real_time_factor", s.real_time_factor},
                            {"encode_ms_per_frame", s.encode_ms_per_frame},
                            {"frames_out_per_second", s.frames_out_per_second},
                            {"clients", s.clients},
                            {"megabytes_per_second", s.megabytes_per_second},
                            {"drops", s.drops},
                            {"drops_total", s.drops_total},
                            {"paused", s.paused}};
  if (!s.solver.empty()) {
    j["solver"] = s.solver;
    j["steps_per_frame"] = s.steps_per_frame;
    j["density_error_percent"] = s.density_error_percent;
    if (s.solver == "dfsph") {
      j["density_iterations_per_step"] = s.density_iterations;
      j["divergence_iterations_per_step"] = s.divergence_iterations;
      j["viscosity_iterations_per_step"] = s.viscosity_iterations;
      j["unconverged_solves"] = s.unconverged_solves;
      j["unconverged_solves_total"] = s.unconverged_total;
      j["error_limited_steps"] = s.error_limited_steps;
    }
    j["speed_limited"] = s.speed_limited;
    j["speed_limited_total"] = s.speed_limited_total;
    j["non_finite"] = s.non_finite;
    j["non_finite_total"] = s.non_finite_total;
    j["wall_clamps"] = s.positions_clamped;
    j["wall_clamps_total"] = s.positions_clamped_total;
    j["threads"] = s.threads;
    j["max_threads"] = s.max_threads;
    j["threads_adaptive"] = s.threads_adaptive;
  }
  return j.dump();
}

void ServerStats::report() {
  const StatsInterval s = sample();
  spdlog::info("{}", format_line(s));
  // Each kind of stability event is warned about once, when it starts (the line counts the rest).
  const auto warn_once = [](bool& warned, std::uint64_t count, const std::string& what) {
    if (count == 0 || warned) return;
    warned = true;
    spdlog::warn("{} (warned once; the stats line counts them, --strict stops the run at the first)", what);
  };
  warn_once(warned_unconverged_, s.unconverged_solves,
            fmt::format("the DFSPH solver stopped {} solves at its iteration limit above their error target in the "
                        "last interval (the density error is then larger than the scene asks for)",
                        s.unconverged_solves));
  warn_once(warned_speed_, s.speed_limited,
            fmt::format("the solver cut {} particle speeds to the scene's speed limit in the last interval: "
                        "the time step or stiffness cannot hold this scene",
                        s.speed_limited));
  warn_once(warned_non_finite_, s.non_finite,
            fmt::format("{} particles became NaN or infinite in the last interval and were stopped on a wall: "
                        "the simulation blew up",
                        s.non_finite));
  warn_once(warned_clamps_, s.positions_clamped,
            fmt::format("the bouncing box put {} positions back into the domain in the last interval: particles "
                        "crossed the walls",
                        s.positions_clamped));
  if (json_) {
    *json_ << to_json_line(s) << '\n';
    json_->flush();
    if (!*json_) spdlog::warn("--stats-json '{}': write failed", json_path_);
  }
}

}  // namespace fluidcast::net
