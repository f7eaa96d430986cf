#pragma once
/// `--token-file` for server and clients alike: the shared secret a client presents in Hello.

#include <string>

namespace fluidcast::app {

/// Reads a token file: its first line without surrounding whitespace. Throws std::runtime_error
/// naming the file when it cannot be read or holds no token. The token itself is never logged.
[[nodiscard]] std::string read_token_file(const std::string& path);

}  // namespace fluidcast::app
