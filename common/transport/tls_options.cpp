#include "transport/tls_options.hpp"

namespace fluidcast::transport {

void add_tls_server_options(CLI::App& app, TlsServerConfig& config) {
  auto* cert = app.add_option("--tls-cert", config.cert_file,
                              "Serve TLS (1.2 or 1.3, AEAD suites only) with this PEM certificate chain (needs --tls-key); "
                              "the server times AES-128-GCM, AES-256-GCM and ChaCha20-Poly1305 at start and prefers "
                              "the fastest here among those a client offers (logged)");
  auto* key = app.add_option("--tls-key", config.key_file, "PEM private key of --tls-cert");
  cert->needs(key);
  key->needs(cert);
  app.add_option("--tls-client-ca", config.client_ca_file,
                 "Mutual TLS: require every client to present a certificate signed by a CA in this PEM file")
      ->needs(cert);
}

void add_tls_client_options(CLI::App& app, TlsClientConfig& config) {
  app.add_flag("--tls", config.enabled,
               "Connect over TLS, verifying the server's certificate and host name (system CA store unless "
               "--tls-ca)");
  auto* ca = app.add_option("--tls-ca", config.ca_file,
                            "PEM file of the CA(s) to trust for the server's certificate (implies --tls)");
  app.add_flag("--tls-insecure", config.insecure,
               "TLS without checking the server's certificate at all: self-signed test set-ups only (implies --tls)")
      ->excludes(ca);
  auto* cert = app.add_option("--tls-cert", config.cert_file,
                              "This client's PEM certificate, for a server that requires one (implies --tls)");
  auto* key = app.add_option("--tls-key", config.key_file, "PEM private key of --tls-cert");
  cert->needs(key);
  key->needs(cert);
}

void finish_tls_client_options(TlsClientConfig& config) {
  if (!config.ca_file.empty() || config.insecure || !config.cert_file.empty()) config.enabled = true;
}

}  // namespace fluidcast::transport
