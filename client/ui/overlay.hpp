#pragma once
/// The viewer's on-screen status and controls, drawn with Dear ImGui over the rendered frame
/// from a ViewerModel: a status panel (connection, time, rates, counters, control buttons,
/// render options), a timeline for replays and a help panel. It holds no state of its own
/// beyond ImGui's: what is shown and what a widget does is the model's.
///
/// Needs a current GL 3.3+ context. With a GLFW window it takes the mouse and keyboard (and
/// passes them on to the window's own callbacks); without one (the headless client) it only draws.

#include <memory>
#include <string>
#include <vector>

#include "ui/viewer_model.hpp"

namespace fluidcast::ui {

/// A rectangle in framebuffer pixels, origin at the top left.
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

class Overlay {
 public:
  /// `glfw_window`: the GLFWwindow* for input, or nullptr to draw only. Nullptr with `error`
  /// set when the GL backend cannot start. One overlay per process.
  [[nodiscard]] static std::unique_ptr<Overlay> create(void* glfw_window, std::string& error);
  ~Overlay();
  Overlay(const Overlay&) = delete;
  Overlay& operator=(const Overlay&) = delete;

  /// Builds the widgets from `model` (applying what the user did to it) and draws them into the
  /// bound framebuffer of `width` x `height` pixels. `now`: the model's clock; `dt`: seconds
  /// since the last call.
  void draw(ViewerModel& model, int width, int height, double now, double dt);
  /// The panels' rectangles in the last draw (empty when hidden).
  [[nodiscard]] const std::vector<PixelRect>& rects() const { return rects_; }
  /// The mouse or keyboard is over (or typing into) a panel: the camera should not take it.
  [[nodiscard]] bool wants_mouse() const;
  [[nodiscard]] bool wants_keyboard() const;

 private:
  Overlay() = default;
  void build(ViewerModel& model, int width, int height, double now);
  void build_timeline(ViewerModel& model, int width, int height);
  /// Records the current panel's rectangle.
  void keep_rect();

  bool with_window_ = false;
  bool laid_out_ = false;
  std::vector<PixelRect> rects_;
  /// The timeline's value while its slider is dragged (the model's time otherwise).
  double drag_time_ = 0;
  bool dragging_ = false;
};

}  // namespace fluidcast::ui
