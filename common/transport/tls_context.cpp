#include "transport/tls_context.hpp"

#include <fmt/format.h>
#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>
#include <openssl/x509err.h>
#include <asio/ssl/error.hpp>
#include <spdlog/spdlog.h>

#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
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
  // No TLS 1.2 renegotiation: a stream writes its records outside Asio's engine once the
  // handshake is done (byte_stream.cpp), and no fluidcast peer renegotiates.
  SSL_CTX_set_options(context->native_handle(), SSL_OP_NO_RENEGOTIATION);
  return context;
}

struct Aead {
  const char* tls13;
  const char* tls12;
  const EVP_CIPHER* (*cipher)();
};

// The AEADs of TLS 1.3 (RFC 8446, B.4, less the CCM suites OpenSSL leaves off by default) and
// their TLS 1.2 ECDHE suites.
const std::array<Aead, 3>& aeads() {
  static const std::array<Aead, 3> all{{
      {"TLS_AES_128_GCM_SHA256", "ECDHE-ECDSA-AES128-GCM-SHA256:ECDHE-RSA-AES128-GCM-SHA256", &EVP_aes_128_gcm},
      {"TLS_AES_256_GCM_SHA384", "ECDHE-ECDSA-AES256-GCM-SHA384:ECDHE-RSA-AES256-GCM-SHA384", &EVP_aes_256_gcm},
      {"TLS_CHACHA20_POLY1305_SHA256", "ECDHE-ECDSA-CHACHA20-POLY1305:ECDHE-RSA-CHACHA20-POLY1305",
       &EVP_chacha20_poly1305},
  }};
  return all;
}

// Seconds to seal `bytes` in 16 KB records with `cipher`: per record a fresh nonce, 13 bytes of
// additional data (the TLS 1.2 record header; TLS 1.3's is 5), the data and a 16-byte tag.
double seal_seconds(const EVP_CIPHER* cipher, std::size_t bytes, int rounds) {
  constexpr std::size_t kRecord = 16384;
  std::vector<unsigned char> in(kRecord, 0x5a), out(kRecord + 32);
  std::array<unsigned char, 32> key{};
  std::array<unsigned char, 12> nonce{};
  std::array<unsigned char, 13> aad{};
  std::array<unsigned char, 16> tag{};
  EVP_CIPHER_CTX* ctx = EVP_CIPHER_CTX_new();
  if (ctx == nullptr) return 0;
  double best = 0;
  bool ok = EVP_EncryptInit_ex(ctx, cipher, nullptr, key.data(), nonce.data()) == 1;
  for (int round = 0; ok && round < rounds; ++round) {
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t done = 0; ok && done < bytes; done += kRecord) {
      const int n = static_cast<int>(std::min(kRecord, bytes - done));
      nonce[11] = static_cast<unsigned char>(done / kRecord);
      int len = 0;
      ok = EVP_EncryptInit_ex(ctx, nullptr, nullptr, nullptr, nonce.data()) == 1 &&
           EVP_EncryptUpdate(ctx, nullptr, &len, aad.data(), static_cast<int>(aad.size())) == 1 &&
           EVP_EncryptUpdate(ctx, out.data(), &len, in.data(), n) == 1 &&
           EVP_EncryptFinal_ex(ctx, out.data() + len, &len) == 1 &&
           EVP_CIPHER_CTX_ctrl(ctx, EVP_CTRL_AEAD_GET_TAG, static_cast<int>(tag.size()), tag.data()) == 1;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (ok && (round == 0 || seconds < best)) best = seconds;
  }
  EVP_CIPHER_CTX_free(ctx);
  return ok ? best : 0;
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

std::vector<AeadCost> measure_aeads(std::size_t bytes, int rounds) {
  std::vector<AeadCost> costs;
  for (const auto& a : aeads()) {
    const double seconds = seal_seconds(a.cipher(), bytes, rounds);
    if (seconds > 0) costs.push_back({a.tls13, a.tls12, seconds, bytes});
  }
  std::stable_sort(costs.begin(), costs.end(), [](const AeadCost& x, const AeadCost& y) { return x.seconds < y.seconds; });
  return costs;
}

double aead_seconds(const std::string& suite, std::size_t bytes, int rounds) {
  for (const auto& a : aeads()) {
    const std::string tls12 = a.tls12;
    if (suite == a.tls13 || tls12.find(suite) != std::string::npos) return seal_seconds(a.cipher(), bytes, rounds);
  }
  return 0;
}

namespace {

/// The servers' cipher order and what seals the records, found once per process.
struct ServerCiphers {
  /// The TLS 1.3 and TLS 1.2 suites, fastest first; "AEAD GB/s, ..." for the log.
  std::string tls13, tls12, order;
  /// Whether kernel TLS could have sealed the records here, in words.
  std::string sealing;
};

const ServerCiphers& server_ciphers() {
  static const ServerCiphers ciphers = [] {
    ServerCiphers c;
    // The fastest AEAD here first, and the server's order wins (TLS 1.3 and 1.2). On this
    // project's 2-core EPYC (VAES) AES-128-GCM leads by about 5 % (docs/performance/stream.md);
    // on a CPU without AES instructions ChaCha20-Poly1305 would.
    for (const auto& cost : measure_aeads(std::size_t{1} << 20, 3)) {
      c.tls13 += (c.tls13.empty() ? "" : ":") + cost.tls13_suite;
      c.tls12 += (c.tls12.empty() ? "" : ":") + cost.tls12_suites;
      c.order += fmt::format("{}{} {:.2f} GB/s", c.order.empty() ? "" : ", ", cost.tls13_suite,
                             cost.bytes_per_second() / 1e9);
    }
    // Kernel TLS would let the kernel seal the records on its copy. The sessions seal them in
    // user space, a frame per SSL_write (byte_stream.cpp); say which this machine could have.
    std::ifstream ulp("/proc/sys/net/ipv4/tcp_available_ulp");
    std::string ulps;
    std::getline(ulp, ulps);
    c.sealing = ulps.find("tls") == std::string::npos
                    ? "records sealed in user space (no kernel TLS: tcp_available_ulp lists '" + ulps + "', no tls module)"
                    : "records sealed in user space (the kernel's tls module is there, but kernel TLS is not used)";
    return c;
  }();
  return ciphers;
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
  const ServerCiphers& ciphers = server_ciphers();
  if (!ciphers.tls13.empty()) {
    if (SSL_CTX_set_ciphersuites(context->native_handle(), ciphers.tls13.c_str()) != 1 ||
        SSL_CTX_set_cipher_list(context->native_handle(), ciphers.tls12.c_str()) != 1)
      throw std::runtime_error("cannot set the TLS cipher order " + ciphers.tls13 + ": " + openssl_reason({}));
    SSL_CTX_set_options(context->native_handle(), SSL_OP_CIPHER_SERVER_PREFERENCE);
    spdlog::info("TLS: the server prefers the fastest AEAD here: {}", ciphers.order);
  }
  spdlog::info("TLS: {}", ciphers.sealing);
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
