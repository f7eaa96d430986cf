#pragma once
/// TLS settings of the server and of the clients, and the OpenSSL contexts made from them:
/// TLS 1.2 at least (1.3 preferred), the server's certificate and key, optional client
/// certificates (mutual TLS), the CA a client trusts (or the system store).

#include <asio/ssl/context.hpp>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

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

/// The server's context. It prefers, among the AEADs a client offers, the fastest on this machine
/// (measure_aeads, once per process; the order is logged). Throws std::runtime_error naming the flag and
/// file at fault (missing, not PEM, key not matching the certificate). A certificate past its
/// end date is loaded with a warning: clients will refuse it, and saying so at start saves a
/// search.
[[nodiscard]] std::shared_ptr<asio::ssl::context> make_server_context(const TlsServerConfig& config);

/// A client's context: verifies the server's chain against `ca_file` or the system store, unless
/// `insecure`. Throws std::runtime_error naming the flag and file at fault.
[[nodiscard]] std::shared_ptr<asio::ssl::context> make_client_context(const TlsClientConfig& config);

/// One AEAD a TLS connection can negotiate, and what it costs here: the seconds to encrypt
/// `bytes` in 16 KB records (each with its own nonce, 13 bytes of additional data and a tag, as
/// TLS does), on this thread, with OpenSSL's EVP interface.
struct AeadCost {
  /// The TLS 1.3 suite ("TLS_AES_128_GCM_SHA256").
  std::string tls13_suite;
  /// The TLS 1.2 suites of the same cipher, ECDSA and RSA ("ECDHE-ECDSA-AES128-GCM-SHA256:...").
  std::string tls12_suites;
  double seconds = 0;
  std::size_t bytes = 0;
  [[nodiscard]] double bytes_per_second() const { return seconds > 0 ? static_cast<double>(bytes) / seconds : 0; }
};

/// AES-128-GCM, AES-256-GCM and ChaCha20-Poly1305 each timed over `bytes` (the best of
/// `rounds`), fastest first.
[[nodiscard]] std::vector<AeadCost> measure_aeads(std::size_t bytes = std::size_t{4} << 20, int rounds = 3);

/// The seconds the AEAD of `tls13_suite` (or of a TLS 1.2 suite naming it) takes to encrypt
/// `bytes` in records, the best of `rounds`; 0 for a cipher it does not know.
[[nodiscard]] double aead_seconds(const std::string& suite, std::size_t bytes, int rounds = 3);

}  // namespace fluidcast::transport
