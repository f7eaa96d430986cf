#include "gl/debug_output.hpp"

#include <glad/gl.h>
#include <spdlog/spdlog.h>

#include <string_view>

namespace fluidcast::gl {

namespace {

void GLAD_API_PTR on_debug_message(GLenum /*source*/, GLenum type, GLuint id, GLenum severity,
                                   GLsizei length, const GLchar* message, const void* /*user*/) {
  const std::string_view text(message, length > 0 ? static_cast<std::size_t>(length) : std::string_view(message).size());
  if (severity == GL_DEBUG_SEVERITY_HIGH || type == GL_DEBUG_TYPE_ERROR) {
    spdlog::error("GL [{}]: {}", id, text);
  } else if (severity == GL_DEBUG_SEVERITY_MEDIUM) {
    spdlog::warn("GL [{}]: {}", id, text);
  } else {
    spdlog::debug("GL [{}]: {}", id, text);
  }
}

}  // namespace

bool enable_debug_output() {
  if (glDebugMessageCallback == nullptr) return false;
  glEnable(GL_DEBUG_OUTPUT);
  glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
  glDebugMessageCallback(on_debug_message, nullptr);
  return true;
}

}  // namespace fluidcast::gl
