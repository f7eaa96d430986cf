#include "render/png_writer.hpp"

#include <png.h>

#include <cstdio>
#include <vector>

namespace fluidcast::render {

bool write_png(const std::string& path, int width, int height, std::span<const std::uint8_t> rgba, std::string& error) {
  if (rgba.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4) {
    error = path + ": pixel buffer has the wrong size";
    return false;
  }
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = PNG_FORMAT_RGBA;
  if (png_image_write_to_file(&image, path.c_str(), 0, rgba.data(), 0, nullptr) == 0) {
    error = path + ": cannot write PNG (" + image.message + ")";
    return false;
  }
  return true;
}

}  // namespace fluidcast::render
