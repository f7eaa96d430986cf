#pragma once
/// Full verification of an MCAP file: every record framed within the file, every chunk
/// decompressed and CRC-checked, every message index entry pointing at a message with its log
/// time, the data-section and summary CRCs, and the summary agreeing with the data.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mcap/mcap_reader.hpp"

namespace fluidcast::mcap {

/// One thing wrong with a file, located.
struct VerifyProblem {
  /// File offset of the damaged record (McapError::kNoOffset when none applies).
  std::uint64_t offset = 0;
  std::string message;
};

/// What verify_mcap() found.
struct VerifyReport {
  std::vector<VerifyProblem> problems;
  std::uint64_t chunks = 0;
  std::uint64_t messages = 0;
  /// A footer with a summary was found.
  bool closed = false;
  [[nodiscard]] bool ok() const { return problems.empty(); }
};

/// Reads all of `path` and reports every problem found (never throws for file content).
[[nodiscard]] VerifyReport verify_mcap(const std::filesystem::path& path, ReaderLimits limits = {});

}  // namespace fluidcast::mcap
