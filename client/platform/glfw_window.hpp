#pragma once
/// A GLFW window with a current GL 4.5 core context, and the input the viewer reads from it.

#include <functional>
#include <memory>
#include <string>

namespace fluidcast::platform {

/// Input callbacks the viewer installs (keys are GLFW key codes).
struct WindowCallbacks {
  std::function<void(int key, int mods)> on_key;
  /// Cursor moved by (dx, dy) pixels while the left button was held.
  std::function<void(double dx, double dy)> on_drag;
  std::function<void(double scroll)> on_scroll;
};

/// Owns the GLFW window (and GLFW itself, one window per process).
class GlfwWindow {
 public:
  /// Opens a window; nullptr with `error` set when GLFW, the display or GL 4.5 are missing.
  [[nodiscard]] static std::unique_ptr<GlfwWindow> create(int width, int height, const std::string& title,
                                                          std::string& error);
  ~GlfwWindow();
  GlfwWindow(const GlfwWindow&) = delete;
  GlfwWindow& operator=(const GlfwWindow&) = delete;

  void set_callbacks(WindowCallbacks callbacks);
  void set_title(const std::string& title);
  /// Framebuffer size in pixels.
  void framebuffer_size(int& width, int& height) const;
  [[nodiscard]] bool should_close() const;
  void request_close();
  void swap_buffers();
  /// Processes pending events (calls the callbacks).
  void poll_events();
  [[nodiscard]] const std::string& renderer_name() const { return renderer_name_; }
  /// The GLFWwindow*, for libraries that need it (the ImGui overlay's input).
  [[nodiscard]] void* native_handle() const { return window_; }

 private:
  GlfwWindow() = default;
  void* window_ = nullptr;
  WindowCallbacks callbacks_;
  bool dragging_ = false;
  double last_x_ = 0, last_y_ = 0;
  std::string renderer_name_;
};

}  // namespace fluidcast::platform
