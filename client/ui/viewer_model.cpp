#include "ui/viewer_model.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace fluidcast::ui {

namespace {
constexpr double kRateWindow = 0.5;  // seconds

bool is_timeline_action(wire::ControlAction action) {
  return action == wire::ControlAction::Seek || action == wire::ControlAction::SetSpeed;
}
}  // namespace

ViewerModel::ViewerModel(SendControl send, double now) : send_(std::move(send)), started_(now), window_start_(now) {}

void ViewerModel::on_scene(const SceneInfoData& scene) {
  if (have_scene_ && scene == scene_) return;
  scene_ = scene;
  have_scene_ = true;
  control_refused_ = false;
  seek_refused_ = false;
  refusal_.clear();
  pending_.clear();
  server_paused_ = false;
  speed_ = 1;
  window_jumped_ = true;
}

void ViewerModel::on_frame(double sim_time, std::uint64_t sequence, std::size_t particles) {
  got_frame_ = true;
  figures_.sim_time = sim_time;
  figures_.sequence = sequence;
  figures_.particles = particles;
  shown_time_ = sim_time;
  // Streams report what arrived (the mailbox may skip some); local sources only what they gave.
  ++frames_taken_;
  figures_.frames_received = std::max(figures_.frames_received, frames_taken_);
}

void ViewerModel::on_draw(std::size_t triangles, double now) {
  figures_.triangles = triangles;
  ++figures_.frames_drawn;
  ++window_drawn_;
  const double span = now - window_start_;
  if (span < kRateWindow) return;
  figures_.rates_measured = true;
  figures_.frames_per_second_drawn = static_cast<double>(window_drawn_) / span;
  const std::uint64_t received = figures_.frames_received;
  figures_.frames_per_second_received = static_cast<double>(received - window_received_base_) / span;
  // A seek, reset or new scene inside the window says nothing about the simulation's speed.
  if (!window_jumped_ && got_frame_) figures_.real_time_factor = (figures_.sim_time - window_sim_start_) / span;
  window_start_ = now;
  window_sim_start_ = figures_.sim_time;
  window_received_base_ = received;
  window_drawn_ = 0;
  window_jumped_ = false;
}

void ViewerModel::on_report(const render::SourceReport& report) {
  figures_.source_status = report.status;
  figures_.address = report.address;
  figures_.connected = report.connected;
  figures_.frames_dropped = report.frames_dropped;
  figures_.frames_skipped = report.frames_skipped;
  figures_.frames_with_repairs = report.frames_with_repairs;
  if (report.latency_ms > 0) figures_.latency_ms = report.latency_ms;
  figures_.frames_received = std::max(figures_.frames_received, report.frames_received);

  // Refusals first: the server answers requests in order, so each one answers the oldest
  // request still pending, which a later reply would otherwise clear.
  for (; refusals_seen_ < report.control_refusals; ++refusals_seen_) {
    wire::ControlAction action = wire::ControlAction::Pause;
    if (!pending_.empty()) {
      action = pending_.front().second;
      pending_.pop_front();
    }
    (is_timeline_action(action) ? seek_refused_ : control_refused_) = true;
    refusal_ = report.last_refusal.empty() ? "the server refused the request" : report.last_refusal;
  }
  if (report.control_replies > replies_seen_ && report.last_reply) {
    replies_seen_ = report.control_replies;
    const render::ControlReply& reply = *report.last_reply;
    while (!pending_.empty() && pending_.front().first <= reply.request_id) pending_.pop_front();
    server_paused_ = reply.paused;
    speed_ = reply.speed > 0 ? reply.speed : 1;
    if (reply.action == wire::ControlAction::Seek || reply.action == wire::ControlAction::Reset ||
        reply.action == wire::ControlAction::Step) {
      shown_time_ = reply.sim_time;
      window_jumped_ = true;
    }
  }
}

std::uint32_t ViewerModel::send(wire::ControlAction action, double value) {
  const std::uint32_t id = send_ ? send_(action, value) : 0;
  if (id != 0) pending_.emplace_back(id, action);
  return id;
}

void ViewerModel::toggle_pause() {
  if (control_enabled()) {
    // The answer sets server_paused_; until it comes, the button shows the old state.
    if (send(server_paused_ ? wire::ControlAction::Resume : wire::ControlAction::Pause) != 0) return;
  }
  // Without control only this window stops taking frames.
  local_paused_ = !local_paused_;
}

void ViewerModel::step() {
  if (control_enabled()) (void)send(wire::ControlAction::Step);
}

void ViewerModel::reset() {
  if (control_enabled()) (void)send(wire::ControlAction::Reset);
}

void ViewerModel::seek(double time) {
  if (!timeline_enabled() || !std::isfinite(time)) return;
  const double target = std::clamp(time, scene_.start_time, scene_.end_time);
  if (send(wire::ControlAction::Seek, target) == 0) return;
  if (server_paused_) (void)send(wire::ControlAction::Step);
}

void ViewerModel::seek_by(double seconds) { seek(shown_time_ + seconds); }

void ViewerModel::set_speed(double speed) {
  if (timeline_enabled() && speed > 0 && speed != speed_) (void)send(wire::ControlAction::SetSpeed, speed);
}

bool ViewerModel::take_render_change(RenderChoice& out) {
  render_.grid = std::clamp(render_.grid, kMinGrid, kMaxGrid);
  if (!(render_.iso_level > 0)) render_.iso_level = applied_render_.iso_level;
  if (render_ == applied_render_) return false;
  applied_render_ = render_;
  out = render_;
  return true;
}

bool ViewerModel::control_enabled() const {
  return have_scene_ && scene_.control_allowed && figures_.connected && !control_refused_;
}

bool ViewerModel::is_replay() const {
  return have_scene_ && scene_.source == wire::Source::Replay && scene_.end_time > scene_.start_time;
}

bool ViewerModel::timeline_enabled() const { return is_replay() && control_enabled() && !seek_refused_; }

double ViewerModel::timeline_fraction() const {
  if (!is_replay()) return 0;
  return std::clamp((shown_time_ - scene_.start_time) / (scene_.end_time - scene_.start_time), 0.0, 1.0);
}

bool ViewerModel::seek_pending() const {
  return std::any_of(pending_.begin(), pending_.end(),
                     [](const auto& p) { return p.second == wire::ControlAction::Seek; });
}

std::string ViewerModel::summary(double now) const {
  if (waiting())
    return fmt::format("waiting for the first frame, {:.1f} s | {}", waiting_seconds(now), figures_.source_status);
  std::string line = fmt::format("{:.1f} fps | t {:.2f} s | ", figures_.frames_per_second_drawn, shown_time_);
  if (figures_.real_time_factor >= 0) line += fmt::format("{:.2f}x real time | ", figures_.real_time_factor);
  line += fmt::format("{} particles | {} | {}", figures_.particles, figures_.source_status, paused() ? "paused" : "running");
  if (is_replay()) line += fmt::format(" | replay {:.0f} %", 100 * timeline_fraction());
  return line;
}

}  // namespace fluidcast::ui
