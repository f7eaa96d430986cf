#include "app/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace fluidcast::app {

void add_log_level_option(CLI::App& app, std::string& level) {
  app.add_option("--log-level", level, "How much to log: trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
}

void apply_log_level(const std::string& level) {
  // Logs go to stderr so that stdout stays free for machine-readable output.
  auto logger = spdlog::stderr_color_mt("fluidcast");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$ %v");
  spdlog::set_level(spdlog::level::from_str(level));
}

}  // namespace fluidcast::app
