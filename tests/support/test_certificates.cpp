#include "test_certificates.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <mutex>
#include <unistd.h>

#include "child_process.hpp"

namespace fluidcast::testing {

std::string test_certificates() {
  static std::once_flag once;
  static std::string dir;
  std::call_once(once, [] {
    const auto path = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test-scratch" /
                      ("certificates-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path);
    const auto result = run_program("/bin/bash", {FLUIDCAST_MAKE_TEST_CERT, path.string(), "--bad"},
                                    std::chrono::seconds(60));
    if (result.exit_code == 0 && std::filesystem::exists(path / "expired.pem")) dir = path.string();
    else ADD_FAILURE() << "scripts/make-test-cert failed: " << result.output;
  });
  return dir;
}

}  // namespace fluidcast::testing
