#pragma once
/// Routes KHR_debug messages of the current context to spdlog (debug builds and --log-level debug).

namespace fluidcast::gl {

/// Installs the callback when the context supports KHR_debug (GL 4.3+); returns whether it did.
bool enable_debug_output();

}  // namespace fluidcast::gl
