#pragma once
/// Command-line conveniences shared by every fluidcast program: one spelling of --log-level.

#include <string>

#include <CLI/CLI.hpp>

namespace fluidcast::app {

/// Adds `--log-level trace|debug|info|warn|error|off` (default info) to a CLI11 app.
void add_log_level_option(CLI::App& app, std::string& level);

/// Applies a level chosen with add_log_level_option() to the default spdlog logger (stderr).
void apply_log_level(const std::string& level);

}  // namespace fluidcast::app
