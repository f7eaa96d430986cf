#include "render/metaball_texture.hpp"

#include <algorithm>

namespace fluidcast::render {

MetaballTexture::MetaballTexture() { glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_width_); }

void MetaballTexture::ensure(gl::Texture& texture, int& capacity_w, int& capacity_h, GLenum format, int w, int h) {
  if (w <= capacity_w && h <= capacity_h) return;
  capacity_w = std::max(capacity_w, w);
  capacity_h = std::max(capacity_h, h);
  texture = gl::Texture(GL_TEXTURE_2D);  // immutable storage: a new name for a new size
  glTextureStorage2D(texture.name(), 1, format, capacity_w, capacity_h);
  glTextureParameteri(texture.name(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(texture.name(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

void MetaballTexture::upload(const wire::Frame& frame) {
  const auto* f32 = frame.particles();
  const auto* q16 = frame.particles_q16();
  q16_ = (f32 == nullptr || f32->size() == 0) && q16 != nullptr && q16->size() > 0;
  count_ = q16_ ? q16->size() : (f32 != nullptr ? f32->size() : 0);
  if (count_ == 0) return;
  const int n = static_cast<int>(count_);
  width_ = std::min(n, max_width_);
  const int full_rows = n / width_;
  const int rest = n % width_;
  const int rows = full_rows + (rest > 0 ? 1 : 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  if (q16_) {
    ensure(q16_texture_, q16_w_, q16_h_, GL_RGBA16, width_, rows);
    const auto* bytes = reinterpret_cast<const std::uint16_t*>(q16->Data());
    glTextureSubImage2D(q16_texture_.name(), 0, 0, 0, width_, full_rows, GL_RGBA, GL_UNSIGNED_SHORT, bytes);
    if (rest > 0) {
      glTextureSubImage2D(q16_texture_.name(), 0, 0, full_rows, rest, 1, GL_RGBA, GL_UNSIGNED_SHORT,
                          bytes + 4 * static_cast<std::size_t>(full_rows) * static_cast<std::size_t>(width_));
    }
    if (const auto* box = frame.q16_box()) q16_box_ = to_box3f(*box);
    q16_radius_scale_ = frame.q16_radius_scale();
  } else {
    ensure(f32_texture_, f32_w_, f32_h_, GL_RGBA32F, width_, rows);
    const auto* bytes = reinterpret_cast<const float*>(f32->Data());
    glTextureSubImage2D(f32_texture_.name(), 0, 0, 0, width_, full_rows, GL_RGBA, GL_FLOAT, bytes);
    if (rest > 0) {
      glTextureSubImage2D(f32_texture_.name(), 0, 0, full_rows, rest, 1, GL_RGBA, GL_FLOAT,
                          bytes + 4 * static_cast<std::size_t>(full_rows) * static_cast<std::size_t>(width_));
    }
  }
}

}  // namespace fluidcast::render
