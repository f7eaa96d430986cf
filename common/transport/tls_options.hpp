#pragma once
/// The TLS flags, the same in every program that takes them: fluidcast-server's, and the
/// clients' (viewer, headless client, fluidcast-bench-stream).

#include <CLI/CLI.hpp>

#include "transport/tls_context.hpp"

namespace fluidcast::transport {

/// --tls-cert, --tls-key, --tls-client-ca.
void add_tls_server_options(CLI::App& app, TlsServerConfig& config);

/// --tls, --tls-ca, --tls-insecure, --tls-cert, --tls-key (any of the last four implies --tls).
void add_tls_client_options(CLI::App& app, TlsClientConfig& config);

/// After parsing: --tls-ca, --tls-insecure or a client certificate switch TLS on.
void finish_tls_client_options(TlsClientConfig& config);

}  // namespace fluidcast::transport
