#pragma once
/// TLS settings of the server and of the clients, and the OpenSSL contexts made from them:
/// TLS 1.2 at least (1.3 preferred), the server's certificate and key, optional client
/// certificates (mutual TLS), the CA a client trusts (or the system store).

#include <asio/ssl/context.hpp>
#include <memory>
#include <string>

namespace fluidcast::transport {

/// fluidcast-server --tls-cert, --tls-key, --tls-client-ca.
struct TlsServerConfig {
  /// PEM certificate chain, the server's own certificate first. Empty: plain TCP.
  std::string cert_file;
  /// PEM private key of that certificate.
  std::string key_file;
  /// PEM CA certificates; when given, every client must present a certificate they signed.
  std::string client_ca_file;
  [[nodiscard]] bool enabled() const { return !cert_file.empty() || !key_file.empty(); }
};

/// The clients' --tls, --tls-ca, --tls-insecure, --tls-cert, --tls-key.
struct TlsClientConfig {
  bool enabled = false;
  /// PEM CA certificates to trust; empty: the system's store.
  std::string ca_file;
  /// Skip every check of the server's certificate (self-signed test set-ups only).
  bool insecure = false;
  /// This client's certificate and key, for a server that requires them (mutual TLS).
  std::string cert_file;
  std::string key_file;
};

/// The server's context. Throws std::runtime_error naming the flag and file at fault (missing,
/// not PEM, key not matching the certificate). A certificate past its end date is loaded with a
/// warning: clients will refuse it, and saying so at start saves a search.
[[nodiscard]] std::shared_ptr<asio::ssl::context> make_server_context(const TlsServerConfig& config);

/// A client's context: verifies the server's chain against `ca_file` or the system store, unless
/// `insecure`. Throws std::runtime_error naming the flag and file at fault.
[[nodiscard]] std::shared_ptr<asio::ssl::context> make_client_context(const TlsClientConfig& config);

}  // namespace fluidcast::transport
