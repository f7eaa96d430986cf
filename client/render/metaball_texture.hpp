#pragma once
/// The particles of a frame as a texture: RGBA32F (x, y, z, radius) uploaded straight from the
/// frame's `particles` bytes, or RGBA16 UNORM from `particles_q16` (dequantised in the shader
/// with the frame's q16_box and q16_radius_scale). Laid out in rows of at most the maximum
/// texture width, so N may exceed it.

#include <cstddef>
#include <optional>

#include "gl/gl_object.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::render {

/// One texture per encoding, reallocated only when a frame needs more texels.
class MetaballTexture {
 public:
  MetaballTexture();
  /// Uploads the frame's particles (one glTextureSubImage2D from the frame's bytes).
  void upload(const wire::Frame& frame);

  [[nodiscard]] GLuint texture() const { return q16_ ? q16_texture_.name() : f32_texture_.name(); }
  [[nodiscard]] std::size_t count() const { return count_; }
  /// Texels per row.
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] bool q16() const { return q16_; }
  [[nodiscard]] const Box3f& q16_box() const { return q16_box_; }
  [[nodiscard]] float q16_radius_scale() const { return q16_radius_scale_; }
  /// The largest texture width of the context (llvmpipe: 16384).
  [[nodiscard]] int max_width() const { return max_width_; }

 private:
  void ensure(gl::Texture& texture, int& capacity_w, int& capacity_h, GLenum format, int w, int h);
  gl::Texture f32_texture_{GL_TEXTURE_2D};
  gl::Texture q16_texture_{GL_TEXTURE_2D};
  int f32_w_ = 0, f32_h_ = 0, q16_w_ = 0, q16_h_ = 0;
  int max_width_ = 16384;
  int width_ = 1;
  std::size_t count_ = 0;
  bool q16_ = false;
  Box3f q16_box_;
  float q16_radius_scale_ = 1.0f;
};

}  // namespace fluidcast::render
