#include "transport/byte_stream.hpp"

#include <asio/post.hpp>
#include <asio/ssl/error.hpp>
#include <asio/ssl/stream.hpp>
#include <asio/write.hpp>
#include <fmt/format.h>
#include <openssl/ssl.h>
#include <openssl/x509v3.h>

namespace fluidcast::transport {

std::string ByteStream::explain(const std::error_code& ec) const { return ec.message(); }

void ByteStream::close() {
  std::error_code ignored;
  socket().shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  socket().close(ignored);
}

bool is_truncation(const std::error_code& ec) { return ec == asio::ssl::error::stream_truncated; }

bool is_tls_failure(const std::error_code& ec) {
  return !is_truncation(ec) && (ec.category() == asio::error::get_ssl_category() ||
                                ec.category() == asio::ssl::error::get_stream_category());
}

bool looks_like_tls(const unsigned char* bytes, std::size_t n) {
  if (n >= 1 && bytes[0] != 0x16) return false;
  if (n >= 2 && bytes[1] != 0x03) return false;
  if (n >= 3 && bytes[2] > 0x04) return false;
  return true;
}

namespace {

class PlainStream final : public ByteStream {
 public:
  // A connected socket, or an executor for a new one.
  template <class Arg>
  explicit PlainStream(Arg&& arg) : socket_(std::forward<Arg>(arg)) {}
  asio::ip::tcp::socket& socket() override { return socket_; }
  bool encrypted() const override { return false; }
  void async_handshake(DoneHandler done) override {
    asio::post(socket_.get_executor(), [done = std::move(done)] { done({}); });
  }
  void async_read_some(asio::mutable_buffer buffer, IoHandler done) override {
    socket_.async_read_some(buffer, std::move(done));
  }
  void async_write(asio::const_buffer buffer, IoHandler done) override {
    asio::async_write(socket_, buffer, std::move(done));
  }
  void try_write(asio::const_buffer buffer) override {
    std::error_code ignored;
    socket_.non_blocking(true, ignored);
    socket_.write_some(buffer, ignored);
  }
  std::string description() const override { return "plain TCP"; }

 private:
  asio::ip::tcp::socket socket_;
};

class TlsStream final : public ByteStream {
 public:
  template <class Arg>
  TlsStream(Arg&& arg, std::shared_ptr<asio::ssl::context> context, asio::ssl::stream_base::handshake_type role,
            const std::string& peer_host)
      : context_(std::move(context)), stream_(std::forward<Arg>(arg), *context_), role_(role) {
    if (role != asio::ssl::stream_base::client || peer_host.empty()) return;
    SSL* ssl = stream_.native_handle();
    std::error_code not_ip;
    (void)asio::ip::make_address(peer_host, not_ip);
    const bool is_ip = !not_ip;
    // SNI carries names only (RFC 6066, 3).
    // (SSL_set_tlsext_host_name without its old-style cast.)
    if (!is_ip)
      SSL_ctrl(ssl, SSL_CTRL_SET_TLSEXT_HOSTNAME, TLSEXT_NAMETYPE_host_name, const_cast<char*>(peer_host.c_str()));
    if ((SSL_CTX_get_verify_mode(context_->native_handle()) & SSL_VERIFY_PEER) == 0) return;
    // OpenSSL's own RFC 6125 check, so that a mismatch is reported as such by the verify result.
    if (is_ip)
      X509_VERIFY_PARAM_set1_ip_asc(SSL_get0_param(ssl), peer_host.c_str());
    else
      SSL_set1_host(ssl, peer_host.c_str());
  }
  asio::ip::tcp::socket& socket() override { return stream_.next_layer(); }
  bool encrypted() const override { return true; }
  void async_handshake(DoneHandler done) override { stream_.async_handshake(role_, std::move(done)); }
  void async_read_some(asio::mutable_buffer buffer, IoHandler done) override {
    stream_.async_read_some(buffer, std::move(done));
  }
  void async_write(asio::const_buffer buffer, IoHandler done) override {
    asio::async_write(stream_, buffer, std::move(done));
  }
  void try_write(asio::const_buffer buffer) override {
    std::error_code ignored;
    stream_.next_layer().non_blocking(true, ignored);
    stream_.write_some(buffer, ignored);
  }
  std::string description() const override {
    const char* cipher = SSL_get_cipher_name(ssl());
    return fmt::format("{}, {}", SSL_get_version(ssl()), cipher ? cipher : "no cipher");
  }
  std::string explain(const std::error_code& ec) const override {
    std::string text = ec.message();
    if (is_truncation(ec)) return "the peer closed the connection";
    if (const long result = SSL_get_verify_result(ssl()); result != X509_V_OK)
      text += fmt::format(": {}", X509_verify_cert_error_string(result));
    return text;
  }
  std::string peer_subject() const override {
    X509* cert = SSL_get1_peer_certificate(ssl());
    if (cert == nullptr) return {};
    char line[256];
    X509_NAME_oneline(X509_get_subject_name(cert), line, sizeof line);
    X509_free(cert);
    return line;
  }

 private:
  // OpenSSL's connection object (asio hands it out only from a non-const stream).
  SSL* ssl() const { return const_cast<asio::ssl::stream<asio::ip::tcp::socket>&>(stream_).native_handle(); }

  std::shared_ptr<asio::ssl::context> context_;
  asio::ssl::stream<asio::ip::tcp::socket> stream_;
  asio::ssl::stream_base::handshake_type role_;
};

}  // namespace

std::unique_ptr<ByteStream> make_plain_stream(asio::ip::tcp::socket socket) {
  return std::make_unique<PlainStream>(std::move(socket));
}

std::unique_ptr<ByteStream> make_tls_stream(asio::ip::tcp::socket socket, std::shared_ptr<asio::ssl::context> context,
                                            asio::ssl::stream_base::handshake_type role,
                                            const std::string& peer_host) {
  return std::make_unique<TlsStream>(std::move(socket), std::move(context), role, peer_host);
}

std::unique_ptr<ByteStream> make_plain_stream(const asio::any_io_executor& executor) {
  return std::make_unique<PlainStream>(executor);
}

std::unique_ptr<ByteStream> make_tls_stream(const asio::any_io_executor& executor,
                                            std::shared_ptr<asio::ssl::context> context,
                                            asio::ssl::stream_base::handshake_type role,
                                            const std::string& peer_host) {
  return std::make_unique<TlsStream>(executor, std::move(context), role, peer_host);
}

}  // namespace fluidcast::transport
