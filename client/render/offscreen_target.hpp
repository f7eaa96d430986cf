#pragma once
/// A framebuffer with an RGBA8 colour and a depth renderbuffer, for rendering without a window.

#include <cstdint>
#include <vector>

#include "gl/gl_object.hpp"

namespace fluidcast::render {

/// Off-screen render target of a fixed size.
class OffscreenTarget {
 public:
  OffscreenTarget(int width, int height);
  /// Binds it as the draw framebuffer.
  void bind() const;
  /// The pixels, RGBA8, top row first (ready for PNG).
  [[nodiscard]] std::vector<std::uint8_t> read_rgba() const;
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  /// False when the driver reports the framebuffer incomplete.
  [[nodiscard]] bool complete() const;

 private:
  int width_, height_;
  gl::Framebuffer framebuffer_;
  gl::Renderbuffer colour_;
  gl::Renderbuffer depth_;
};

}  // namespace fluidcast::render
