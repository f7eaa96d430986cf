#include "net/server_stats.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <stdexcept>

namespace fluidcast::net {

ServerStats::ServerStats(const FrameLoop& loop, const StreamServer& server,
                         const std::string& json_path)
    : loop_(loop),
      server_(server),
      json_path_(json_path),
      last_time_(std::chrono::steady_clock::now()),
      last_loop_(loop.counters()),
      last_server_(server.counters()) {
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
  last_time_ = now;
  last_loop_ = loop;
  last_server_ = server;
  return s;
}

std::string ServerStats::format_line(const StatsInterval& s) {
  return fmt::format(
      "sim t={:.2f}s{}, steps/s {:.1f}, real-time x{:.2f}{}, encode {:.2f} ms/frame, frames out/s "
      "{:.1f}, clients {}, {:.2f} MB/s, drops {} (total {})",
      s.sim_time, s.paused ? " (paused)" : "", s.steps_per_second, s.real_time_factor,
      !s.paused && s.real_time_factor < 0.95 ? " (cannot keep real time)" : "",
      s.encode_ms_per_frame, s.frames_out_per_second, s.clients, s.megabytes_per_second, s.drops,
      s.drops_total);
}

std::string ServerStats::to_json_line(const StatsInterval& s) {
  const nlohmann::json j = {{"wall_seconds", s.wall_seconds},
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
  return j.dump();
}

void ServerStats::report() {
  const StatsInterval s = sample();
  spdlog::info("{}", format_line(s));
  if (json_) {
    *json_ << to_json_line(s) << '\n';
    json_->flush();
    if (!*json_) spdlog::warn("--stats-json '{}': write failed", json_path_);
  }
}

}  // namespace fluidcast::net
