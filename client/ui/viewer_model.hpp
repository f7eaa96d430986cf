#pragma once
/// What the viewer's on-screen status and controls show and do, without a window: the render
/// loop feeds it frames, draws and source reports; keys and widgets call its actions; the ImGui
/// layer (overlay.hpp) only draws what it holds. Tests drive it directly.
///
/// Control goes through the frame source to a server that allows it. Paused, speed and, after a
/// seek, the timeline's time follow the server's ControlAck, not the request: the screen shows
/// what the server did. A refused request disables its controls (pause / step / reset, or the
/// timeline for a seek or a speed) until the next connection.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "protocol/messages.hpp"
#include "render/frame_source.hpp"

namespace fluidcast::ui {

/// The render options the widgets change; the viewer applies them to its renderer.
struct RenderChoice {
  float iso_level = 0.25f;
  int grid = 64;
  /// Indices into kFieldPasses / kMarchingCubesStages.
  int field_pass = 0;
  int marching_cubes = 0;
  bool wireframe = false;
  /// Index into kRenderers.
  int renderer = 0;
  friend bool operator==(const RenderChoice&, const RenderChoice&) = default;
};
inline constexpr const char* kRenderers[] = {"metaballs", "screen-space", "auto"};
inline constexpr const char* kFieldPasses[] = {"cpu", "compute"};
inline constexpr const char* kMarchingCubesStages[] = {"geometry", "compute", "cpu"};
inline constexpr int kMinGrid = 8, kMaxGrid = 512;

/// The replay speeds offered (a SetSpeed control each).
inline constexpr double kSpeeds[] = {0.25, 0.5, 1, 2, 4};

/// The keys, for the help panel (and the log).
inline constexpr std::pair<const char*, const char*> kKeys[] = {
    {"space", "pause / resume (for everyone when the server allows control)"},
    {"N", "step one frame (paused, with control)"},
    {"left / right", "seek a second back / forward (replays)"},
    {"+ / -", "iso level"},
    {"[ / ]", "grid resolution"},
    {"V", "renderer: metaballs / screen-space / auto"},
    {"F", "field pass: cpu / compute"},
    {"M", "marching cubes: geometry / compute / cpu"},
    {"W", "wireframe"},
    {"O", "orbit"},
    {"R", "reset camera"},
    {"S", "screenshot"},
    {"U", "show / hide this overlay"},
    {"H", "this help"},
    {"Esc", "quit"},
    {"mouse", "drag to orbit, scroll to zoom"},
};

/// Numbers for the status panel, updated from frames, draws and reports.
struct StatusFigures {
  std::string source_status;
  std::string address;
  bool connected = false;
  double sim_time = 0;
  /// The rates below have been measured (over at least half a second).
  bool rates_measured = false;
  /// Simulated seconds per wall second over the last half second or more without a seek, reset
  /// or new scene (negative until such a window has passed).
  double real_time_factor = -1;
  double frames_per_second_received = 0;
  double frames_per_second_drawn = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t frames_drawn = 0;
  std::uint64_t frames_dropped = 0;
  /// Frames that came but were not drawn (this client slower than the stream), apart from the
  /// server's drops.
  std::uint64_t frames_skipped = 0;
  std::uint64_t frames_with_repairs = 0;
  double latency_ms = 0;
  std::uint64_t sequence = 0;
  std::size_t particles = 0;
  std::size_t triangles = 0;
  std::string renderer;
};

class ViewerModel {
 public:
  /// Sends a control to the frame's producer: the request id, or 0 when it cannot be sent.
  using SendControl = std::function<std::uint32_t(wire::ControlAction action, double value)>;
  explicit ViewerModel(SendControl send, double now = 0);

  // --- inputs, from the render loop (`now`: wall seconds, any fixed origin)
  /// The scene of the frames now coming; a different one (a new connection or scene) clears the
  /// refusals and the pending requests.
  void on_scene(const SceneInfoData& scene);
  void on_frame(double sim_time, std::uint64_t sequence, std::size_t particles);
  void on_draw(std::size_t triangles, double now);
  void on_report(const render::SourceReport& report);
  void set_renderer_name(std::string name) { figures_.renderer = std::move(name); }
  /// A display without input (the headless client's --overlay): no buttons, no hints.
  void set_interactive(bool interactive) { interactive_ = interactive; }
  [[nodiscard]] bool interactive() const { return interactive_; }

  // --- actions, from keys and widgets
  void toggle_pause();
  void step();
  void reset();
  /// Seeks a replay to `time` (clamped to the recording); a paused server also steps, so that
  /// the frame there is shown.
  void seek(double time);
  void seek_by(double seconds);
  void set_speed(double speed);
  void toggle_help() { help_visible_ = !help_visible_; }
  void toggle_overlay() { overlay_visible_ = !overlay_visible_; }
  /// The widgets' render options; changes are taken by take_render_change().
  [[nodiscard]] RenderChoice& render_choice() { return render_; }
  void set_render_choice(const RenderChoice& choice) { render_ = applied_render_ = choice; }
  /// The render options when they changed since the last call.
  [[nodiscard]] bool take_render_change(RenderChoice& out);

  // --- what the widgets show
  [[nodiscard]] const StatusFigures& figures() const { return figures_; }
  [[nodiscard]] bool have_scene() const { return have_scene_; }
  [[nodiscard]] const SceneInfoData& scene() const { return scene_; }
  /// Before the first frame: "waiting for the server's first frame, 2.3 s".
  [[nodiscard]] bool waiting() const { return !got_frame_; }
  [[nodiscard]] double waiting_seconds(double now) const { return now - started_; }
  /// Pause / step / reset can be asked for: the scene allows control, the source is connected
  /// and the server has not refused.
  [[nodiscard]] bool control_enabled() const;
  [[nodiscard]] bool is_replay() const;
  /// The timeline can seek (a replay with control, no seek refused).
  [[nodiscard]] bool timeline_enabled() const;
  /// The time the timeline shows: the newest frame's, or the one the server acknowledged after a
  /// seek, reset or step, whichever came last.
  [[nodiscard]] double shown_time() const { return shown_time_; }
  /// shown_time() as a share of the recording (0 to 1; 0 for live sources).
  [[nodiscard]] double timeline_fraction() const;
  /// Paused for everyone (the server said so) or only here (no control).
  [[nodiscard]] bool paused() const { return server_paused_ || local_paused_; }
  [[nodiscard]] bool server_paused() const { return server_paused_; }
  /// The render loop takes frames from the source: not while paused here only.
  [[nodiscard]] bool takes_frames() const { return !local_paused_; }
  [[nodiscard]] double speed() const { return speed_; }
  /// A seek sent and not yet answered.
  [[nodiscard]] bool seek_pending() const;
  /// Why the last refused control was refused ("" when none was).
  [[nodiscard]] const std::string& refusal() const { return refusal_; }
  [[nodiscard]] bool help_visible() const { return help_visible_; }
  [[nodiscard]] bool overlay_visible() const { return overlay_visible_; }
  /// One line for a window title or a log: state, rates, time.
  [[nodiscard]] std::string summary(double now) const;

 private:
  std::uint32_t send(wire::ControlAction action, double value = 0);

  SendControl send_;
  double started_ = 0;
  SceneInfoData scene_;
  bool have_scene_ = false;
  bool got_frame_ = false;
  StatusFigures figures_;
  RenderChoice render_, applied_render_;

  bool local_paused_ = false;
  bool server_paused_ = false;
  double speed_ = 1;
  double shown_time_ = 0;
  bool control_refused_ = false;
  bool seek_refused_ = false;
  std::string refusal_;
  /// Requests sent and not yet answered, oldest first.
  std::deque<std::pair<std::uint32_t, wire::ControlAction>> pending_;
  std::uint64_t replies_seen_ = 0;
  std::uint64_t refusals_seen_ = 0;

  // Rates over a window of at least half a second.
  double window_start_ = 0;
  double window_sim_start_ = 0;
  std::uint64_t frames_taken_ = 0;
  std::uint64_t window_received_base_ = 0;
  std::uint64_t window_drawn_ = 0;
  bool window_jumped_ = false;

  bool help_visible_ = false;
  bool overlay_visible_ = true;
  bool interactive_ = true;
};

}  // namespace fluidcast::ui
