#pragma once
/// The programs' frame input: --connect HOST:PORT (the stream client) or --synthetic N.

#include <cstdint>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "render/frame_source.hpp"

namespace fluidcast::client {

/// Options choosing where frames come from.
struct FrameSourceOptions {
  std::string connect;
  std::string token_file;
  std::uint32_t synthetic_balls = 0;
  float synthetic_radius = 0;
  bool synthetic_q16 = false;
  /// Render a recording file instead (no server).
  std::string replay;
  /// Record every received frame to this MCAP file (a tap on the stream).
  std::string record;
  /// Stream client: the name sent in Hello, whether to reconnect, whether alive() ends once the
  /// server says Bye (headless) or keeps waiting for it to come back (viewer).
  std::string client_name = "fluidcast";
  bool reconnect = true;
  bool exit_when_gone = false;
};

/// Adds --connect, --token-file, --synthetic, --synthetic-radius, --synthetic-q16.
void add_frame_source_options(CLI::App& app, FrameSourceOptions& options);

/// Opens the chosen source; nullptr with `error` when it cannot.
[[nodiscard]] std::unique_ptr<render::FrameSource> open_frame_source(const FrameSourceOptions& options,
                                                                     std::string& error);

}  // namespace fluidcast::client
