#pragma once
/// The programs' frame input: --connect HOST:PORT (the stream client) or --synthetic N.

#include <cstdint>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "render/frame_source.hpp"
#include "transport/tls_context.hpp"

namespace fluidcast::client {

/// Options choosing where frames come from.
struct FrameSourceOptions {
  std::string connect;
  std::string token_file;
  /// --tls and friends, for --connect.
  transport::TlsClientConfig tls;
  std::uint32_t synthetic_balls = 0;
  float synthetic_radius = 0;
  bool synthetic_q16 = false;
  /// Render a recording file instead (no server).
  std::string replay;
  /// --replay at the recording's pace, with pause, step, seek and speed (the viewer), instead of
  /// every frame as fast as they are asked for (the headless client).
  bool paced_replay = false;
  /// Record every received frame to this MCAP file (a tap on the stream).
  std::string record;
  /// Stream client: the name sent in Hello, whether to reconnect, whether alive() ends once the
  /// server says Bye (headless) or keeps waiting for it to come back (viewer).
  std::string client_name = "fluidcast";
  bool reconnect = true;
  bool exit_when_gone = false;
  /// Stream client: 0 hands the render loop the newest frame; K hands it every K-th frame
  /// received from the first, queued (ClientOptions::pick_every; the headless --every).
  std::uint32_t pick_every = 0;
};

/// Adds --connect, --token-file, the TLS flags (--tls, --tls-ca, --tls-insecure, --tls-cert,
/// --tls-key), --synthetic, --synthetic-radius, --synthetic-q16, --replay, --record.
void add_frame_source_options(CLI::App& app, FrameSourceOptions& options);

/// Opens the chosen source; nullptr with `error` when it cannot.
[[nodiscard]] std::unique_ptr<render::FrameSource> open_frame_source(const FrameSourceOptions& options,
                                                                     std::string& error);

/// At the end of a run: false, with an error naming the recording, when `report` counts frames of
/// it that could not be read back (damaged chunks, each warned about when skipped). The clients
/// then exit with status 4.
[[nodiscard]] bool all_frames_readable(const render::SourceReport& report, const FrameSourceOptions& options);

}  // namespace fluidcast::client
