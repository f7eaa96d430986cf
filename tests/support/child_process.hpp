#pragma once
/// Test support: a real child process with its stdout+stderr captured, for integration tests
/// that drive the fluidcast programs as a user would.

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace fluidcast::testing {

/// A running program. Killed (SIGKILL) on destruction if it is still running.
class ChildProcess {
 public:
  ChildProcess(const std::string& executable, std::vector<std::string> args,
               std::vector<std::string> extra_env = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Reads output until `marker` appears followed by a complete line; returns the rest of that
  /// line after the marker. (No std::regex: GCC 12 warns inside it under ASan.)
  std::optional<std::string> wait_for_output(const std::string& marker, std::chrono::milliseconds timeout);
  /// Sends a signal.
  void signal(int sig);
  /// The exit code once the process exits within `timeout` (-signal if killed by one).
  std::optional<int> wait_exit(std::chrono::milliseconds timeout);
  /// Everything read so far.
  [[nodiscard]] const std::string& output() const { return output_; }
  /// The process id (for /proc figures such as its resident memory).
  [[nodiscard]] pid_t pid() const { return pid_; }

 private:
  void drain(int timeout_ms);
  pid_t pid_ = -1;
  int out_ = -1;
  bool exited_ = false;
  int status_ = 0;
  std::string output_;
};

/// Runs a program to completion (at most `timeout`), returning its exit code and output.
struct RunResult {
  int exit_code = -1;
  std::string output;
};
RunResult run_program(const std::string& executable, std::vector<std::string> args,
                      std::chrono::milliseconds timeout, std::vector<std::string> extra_env = {});

/// A fresh scratch directory for the current test under the build tree.
std::string scratch_dir();

}  // namespace fluidcast::testing
