#pragma once
/// A headless GL 4.5 core context through EGL: Mesa's surfaceless platform first, then the EGL
/// device platform (a GPU without a display server), then the default display with a 1x1 pbuffer.
/// Rendering goes to the caller's framebuffer objects.

#include <memory>
#include <string>

namespace fluidcast::platform {

/// Owns the EGL display and context; the context is current on the creating thread.
class EglContext {
 public:
  /// Creates the context and loads GL; nullptr with `error` set when no platform works.
  [[nodiscard]] static std::unique_ptr<EglContext> create(std::string& error);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  /// Which EGL platform was used ("surfaceless", "device", "default").
  [[nodiscard]] const std::string& platform_name() const { return platform_name_; }
  /// GL_RENDERER of the context (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
  [[nodiscard]] const std::string& renderer_name() const { return renderer_name_; }

 private:
  EglContext() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
  void* surface_ = nullptr;
  std::string platform_name_;
  std::string renderer_name_;
};

}  // namespace fluidcast::platform
