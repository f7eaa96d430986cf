#include "transport/tls_context.hpp"

#include <fmt/format.h>
#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>
#include <openssl/x509err.h>
#include <asio/ssl/error.hpp>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <stdexcept>

namespace fluidcast::transport {

namespace {

// OpenSSL's reason for the last failure on this thread (the error queue is cleared).
std::string openssl_reason(const std::error_code& ec) {
  unsigned long code = 0, last = 0;
  while ((code = ERR_get_error()) != 0) last = code;
  if (last != 0) {
    char text[256];
    ERR_error_string_n(last, text, sizeof text);
    return text;
  }
  return ec ? ec.message() : "unknown OpenSSL error";
}

void require_file(const std::string& flag, const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(fmt::format("{} {}: no such file", flag, path));
}

void load_or_throw(const std::string& flag, const std::string& path, auto&& load) {
  require_file(flag, path);
  std::error_code ec;
  load(ec);
  if (ec) throw std::runtime_error(fmt::format("{} {}: {}", flag, path, openssl_reason(ec)));
}

std::shared_ptr<asio::ssl::context> base_context(asio::ssl::context::method method) {
  auto context = std::make_shared<asio::ssl::context>(method);
  context->set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                       asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 |
                       asio::ssl::context::no_tlsv1_1 | asio::ssl::context::single_dh_use);
  SSL_CTX_set_min_proto_version(context->native_handle(), TLS1_2_VERSION);
  return context;
}

// Certificate and key of this side; checks that they belong together.
void use_certificate(asio::ssl::context& context, const std::string& cert_flag, const std::string& cert,
                     const std::string& key_flag, const std::string& key) {
  load_or_throw(cert_flag, cert, [&](std::error_code& ec) { context.use_certificate_chain_file(cert, ec); });
  require_file(key_flag, key);
  std::error_code ec;
  context.use_private_key_file(key, asio::ssl::context::pem, ec);
  if (ec && ec.category() == asio::error::get_ssl_category() &&
      ERR_GET_REASON(static_cast<unsigned long>(ec.value())) == X509_R_KEY_VALUES_MISMATCH)
    throw std::runtime_error(fmt::format("{} {} is not the key of {} {}", key_flag, key, cert_flag, cert));
  if (ec) throw std::runtime_error(fmt::format("{} {}: {}", key_flag, key, openssl_reason(ec)));
  if (SSL_CTX_check_private_key(context.native_handle()) != 1)
    throw std::runtime_error(fmt::format("{} {} is not the key of {} {}", key_flag, key, cert_flag, cert));
}

}  // namespace

std::shared_ptr<asio::ssl::context> make_server_context(const TlsServerConfig& config) {
  if (config.cert_file.empty() || config.key_file.empty())
    throw std::runtime_error("TLS needs both --tls-cert FILE and --tls-key FILE");
  auto context = base_context(asio::ssl::context::tls_server);
  use_certificate(*context, "--tls-cert", config.cert_file, "--tls-key", config.key_file);
  if (X509* cert = SSL_CTX_get0_certificate(context->native_handle()); cert != nullptr) {
    if (X509_cmp_current_time(X509_get0_notAfter(cert)) < 0)
      spdlog::warn("--tls-cert {}: the certificate has expired; clients that verify it will refuse to connect",
                   config.cert_file);
    else if (X509_cmp_current_time(X509_get0_notBefore(cert)) > 0)
      spdlog::warn("--tls-cert {}: the certificate is not valid yet; clients that verify it will refuse to connect",
                   config.cert_file);
  }
  if (!config.client_ca_file.empty()) {
    load_or_throw("--tls-client-ca", config.client_ca_file,
                  [&](std::error_code& ec) { context->load_verify_file(config.client_ca_file, ec); });
    // The CA names the server asks for, so that a client holding several certificates picks one.
    if (STACK_OF(X509_NAME)* names = SSL_load_client_CA_file(config.client_ca_file.c_str()); names != nullptr)
      SSL_CTX_set_client_CA_list(context->native_handle(), names);
    context->set_verify_mode(asio::ssl::verify_peer | asio::ssl::verify_fail_if_no_peer_cert);
  }
  return context;
}

std::shared_ptr<asio::ssl::context> make_client_context(const TlsClientConfig& config) {
  auto context = base_context(asio::ssl::context::tls_client);
  if (config.insecure) {
    spdlog::warn("--tls-insecure: the server's certificate is NOT checked (neither its CA, its dates nor its "
                 "host name): the stream is encrypted, but anyone on the path can pose as the server and read "
                 "the token. For self-signed test set-ups only; give --tls-ca FILE instead");
    context->set_verify_mode(asio::ssl::verify_none);
  } else {
    if (!config.ca_file.empty()) {
      load_or_throw("--tls-ca", config.ca_file,
                    [&](std::error_code& ec) { context->load_verify_file(config.ca_file, ec); });
    } else {
      std::error_code ec;
      context->set_default_verify_paths(ec);
      if (ec) throw std::runtime_error("cannot load the system's CA store: " + openssl_reason(ec));
    }
    context->set_verify_mode(asio::ssl::verify_peer);
  }
  if (!config.cert_file.empty() || !config.key_file.empty()) {
    if (config.cert_file.empty() || config.key_file.empty())
      throw std::runtime_error("a client certificate needs both --tls-cert FILE and --tls-key FILE");
    use_certificate(*context, "--tls-cert", config.cert_file, "--tls-key", config.key_file);
  }
  return context;
}

}  // namespace fluidcast::transport
