#include "render/offscreen_target.hpp"

#include <cstring>

namespace fluidcast::render {

OffscreenTarget::OffscreenTarget(int width, int height) : width_(width), height_(height) {
  glNamedRenderbufferStorage(colour_.name(), GL_RGBA8, width, height);
  glNamedRenderbufferStorage(depth_.name(), GL_DEPTH_COMPONENT24, width, height);
  glNamedFramebufferRenderbuffer(framebuffer_.name(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_.name());
  glNamedFramebufferRenderbuffer(framebuffer_.name(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_.name());
}

void OffscreenTarget::bind() const { glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_.name()); }

bool OffscreenTarget::complete() const {
  return glCheckNamedFramebufferStatus(framebuffer_.name(), GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
}

std::vector<std::uint8_t> OffscreenTarget::read_rgba() const {
  const std::size_t row = static_cast<std::size_t>(width_) * 4;
  std::vector<std::uint8_t> bottom_up(row * static_cast<std::size_t>(height_));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_.name());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
  std::vector<std::uint8_t> top_down(bottom_up.size());
  for (int y = 0; y < height_; ++y) {
    std::memcpy(top_down.data() + static_cast<std::size_t>(y) * row,
                bottom_up.data() + static_cast<std::size_t>(height_ - 1 - y) * row, row);
  }
  return top_down;
}

}  // namespace fluidcast::render
