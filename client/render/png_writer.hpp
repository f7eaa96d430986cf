#pragma once
/// Writes RGBA8 images as PNG (libpng).

#include <cstdint>
#include <span>
#include <string>

namespace fluidcast::render {

/// Writes `rgba` (top row first) to `path`; false with `error` naming the file on failure.
bool write_png(const std::string& path, int width, int height, std::span<const std::uint8_t> rgba, std::string& error);

}  // namespace fluidcast::render
