#pragma once
/// Shared-secret tokens for `--token-file`: comparing them without leaking,
/// through timing, how much of a guess was right. Tokens are never logged.

#include <string>
#include <string_view>

namespace fluidcast::net {

/// True when `given` equals `expected`. Runs in time that depends only on the lengths, not on
/// where the first difference is.
[[nodiscard]] bool constant_time_equal(std::string_view given, std::string_view expected);

/// Token files are read with app::read_token_file (common/app/token_file.hpp), shared with clients.

}  // namespace fluidcast::net
