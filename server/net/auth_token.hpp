#pragma once
/// Shared-secret tokens for `--token-file`: reading them and comparing them without leaking,
/// through timing, how much of a guess was right. Tokens are never logged.

#include <string>
#include <string_view>

namespace fluidcast::net {

/// True when `given` equals `expected`. Runs in time that depends only on the lengths, not on
/// where the first difference is.
[[nodiscard]] bool constant_time_equal(std::string_view given, std::string_view expected);

/// Reads a token file: its first line without surrounding whitespace. Throws std::runtime_error
/// naming the file when it cannot be read or holds no token.
[[nodiscard]] std::string read_token_file(const std::string& path);

}  // namespace fluidcast::net
