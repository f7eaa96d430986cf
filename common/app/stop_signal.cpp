#include "app/stop_signal.hpp"

#include <csignal>

namespace fluidcast::app {
namespace {

volatile std::sig_atomic_t received = 0;

extern "C" void on_stop_signal(int sig) {
  // A second signal while the loop winds down takes the default action (ends the process).
  if (received != 0) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  received = sig;
}

}  // namespace

void install_stop_signals() {
  static const bool installed = [] {
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
    return true;
  }();
  (void)installed;
}

int stop_signal() { return received; }

}  // namespace fluidcast::app
