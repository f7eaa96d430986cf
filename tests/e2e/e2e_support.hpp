#pragma once
/// Helpers shared by the end-to-end tests: starting the server, reading PNGs.

#include <cstdint>
#include <memory>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "child_process.hpp"

namespace fluidcast::testing {

/// Environment for a GL client process (the viewer under xvfb-run). Under ASan, leak checking is
/// off for the GL process only: Mesa keeps allocations for the process lifetime whose stacks end
/// in libasan, so no suppression matches them (tests/render/CMakeLists.txt does the same).
inline std::vector<std::string> viewer_env() {
  return {"ASAN_OPTIONS=detect_leaks=0:abort_on_error=1", std::string("LSAN_OPTIONS=suppressions=") + FLUIDCAST_LSAN_SUPP};
}

/// Environment for the headless client: the same, with EGL and no display.
inline std::vector<std::string> headless_env() {
  std::vector<std::string> env = viewer_env();
  env.insert(env.begin(), "EGL_PLATFORM=surfaceless");
  return env;
}

/// Starts fluidcast-server on a free port and returns it with its port (0 when it failed).
inline std::unique_ptr<ChildProcess> start_server(std::vector<std::string> args, std::uint16_t& port) {
  args.insert(args.end(), {"--port", "0", "--stats-interval", "0.5"});
  auto server = std::make_unique<ChildProcess>(FLUIDCAST_SERVER_EXE, std::move(args));
  // "listening on 127.0.0.1:PORT[ (control allowed)]"
  const auto found = server->wait_for_output("listening on 127.0.0.1:", std::chrono::seconds(30));
  port = found ? static_cast<std::uint16_t>(std::strtoul(found->c_str(), nullptr, 10)) : 0;
  return server;
}

/// An RGBA image read from a PNG file.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
};
/// Reads a PNG (8-bit RGBA or RGB); empty image when it cannot.
Image read_png(const std::string& path);

/// The share of fluid pixels: the surface is shaded blue, clearly bluer than the dark background
/// and the grey box outline.
inline double fluid_fraction(const Image& image) {
  std::size_t fluid = 0;
  const std::size_t n = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  for (std::size_t i = 0; i < n; ++i) {
    const int r = image.rgba[4 * i], g = image.rgba[4 * i + 1], b = image.rgba[4 * i + 2];
    if (b > 90 && b > r + 40 && b > g + 10) ++fluid;
  }
  return static_cast<double>(fluid) / static_cast<double>(n);
}

}  // namespace fluidcast::testing
