#include "net/net_error.hpp"

#include <asio/error.hpp>
#include <spdlog/spdlog.h>

namespace fluidcast::net {

bool fail(const std::error_code& ec, std::string_view what) {
  if (ec == asio::error::operation_aborted) return false;
  if (ec == asio::error::eof || ec == asio::error::connection_reset ||
      ec == asio::error::broken_pipe)
    spdlog::info("{}: {}", what, ec.message());
  else
    spdlog::warn("{}: {}", what, ec.message());
  return true;
}

}  // namespace fluidcast::net
