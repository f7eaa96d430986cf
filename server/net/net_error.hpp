#pragma once
/// The one place where asynchronous network code reports failures.

#include <string_view>
#include <system_error>

namespace fluidcast::net {

/// Logs a failed asynchronous operation `what` (naming the peer where there is one), unless it
/// was cancelled on purpose (operation_aborted). Returns false for cancellations.
bool fail(const std::error_code& ec, std::string_view what);

}  // namespace fluidcast::net
