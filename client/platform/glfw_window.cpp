#include "platform/glfw_window.hpp"

#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace fluidcast::platform {

namespace {

GlfwWindow* owner(GLFWwindow* w) { return static_cast<GlfwWindow*>(glfwGetWindowUserPointer(w)); }

}  // namespace

std::unique_ptr<GlfwWindow> GlfwWindow::create(int width, int height, const std::string& title,
                                               std::string& error) {
  if (glfwInit() != GLFW_TRUE) {
    const char* description = nullptr;
    glfwGetError(&description);
    error = std::string("GLFW: cannot initialise (") + (description ? description : "no display?") + ")";
    return nullptr;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow* window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (window == nullptr) {
    const char* description = nullptr;
    glfwGetError(&description);
    error = std::string("GLFW: cannot open a GL 4.5 core window (") + (description ? description : "unknown") + ")";
    glfwTerminate();
    return nullptr;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(0);
  if (gladLoadGL(glfwGetProcAddress) == 0) {
    error = "GLFW: cannot load GL 4.5 entry points";
    glfwDestroyWindow(window);
    glfwTerminate();
    return nullptr;
  }
  std::unique_ptr<GlfwWindow> self(new GlfwWindow());
  self->window_ = window;
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  self->renderer_name_ = renderer != nullptr ? renderer : "unknown";
  glfwSetWindowUserPointer(window, self.get());
  glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int mods) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
    if (auto* o = owner(w); o->callbacks_.on_key) o->callbacks_.on_key(key, mods);
  });
  glfwSetMouseButtonCallback(window, [](GLFWwindow* w, int button, int action, int) {
    if (button != GLFW_MOUSE_BUTTON_LEFT) return;
    auto* o = owner(w);
    o->dragging_ = action == GLFW_PRESS;
    glfwGetCursorPos(w, &o->last_x_, &o->last_y_);
  });
  glfwSetCursorPosCallback(window, [](GLFWwindow* w, double x, double y) {
    auto* o = owner(w);
    if (o->dragging_ && o->callbacks_.on_drag) o->callbacks_.on_drag(x - o->last_x_, y - o->last_y_);
    o->last_x_ = x;
    o->last_y_ = y;
  });
  glfwSetScrollCallback(window, [](GLFWwindow* w, double, double dy) {
    if (auto* o = owner(w); o->callbacks_.on_scroll) o->callbacks_.on_scroll(dy);
  });
  return self;
}

GlfwWindow::~GlfwWindow() {
  if (window_ != nullptr) glfwDestroyWindow(static_cast<GLFWwindow*>(window_));
  glfwTerminate();
}

void GlfwWindow::set_callbacks(WindowCallbacks callbacks) { callbacks_ = std::move(callbacks); }
void GlfwWindow::set_title(const std::string& title) { glfwSetWindowTitle(static_cast<GLFWwindow*>(window_), title.c_str()); }
void GlfwWindow::framebuffer_size(int& width, int& height) const {
  glfwGetFramebufferSize(static_cast<GLFWwindow*>(window_), &width, &height);
}
bool GlfwWindow::should_close() const { return glfwWindowShouldClose(static_cast<GLFWwindow*>(window_)) != 0; }
void GlfwWindow::request_close() { glfwSetWindowShouldClose(static_cast<GLFWwindow*>(window_), GLFW_TRUE); }
void GlfwWindow::swap_buffers() { glfwSwapBuffers(static_cast<GLFWwindow*>(window_)); }
void GlfwWindow::poll_events() { glfwPollEvents(); }

}  // namespace fluidcast::platform
