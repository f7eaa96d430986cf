#pragma once
/// SIGINT and SIGTERM as a request to stop, for the clients' render loops: the loop ends at its
/// next turn, so that what it writes (a --record tap's footer, the stats lines, a screenshot) is
/// closed as on a normal end rather than cut off.

namespace fluidcast::app {

/// Installs the handlers (once per process; later calls do nothing).
void install_stop_signals();
/// The signal that asked to stop (SIGINT, SIGTERM), or 0 while none did.
[[nodiscard]] int stop_signal();

}  // namespace fluidcast::app
