#include "transport/byte_stream.hpp"

#include <asio/post.hpp>
#include <asio/ssl/error.hpp>
#include <asio/ssl/stream.hpp>
#include <asio/write.hpp>
#include <fmt/format.h>
#include <new>
#include <vector>
#include <openssl/bio.h>
#include <openssl/err.h>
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

/// Where OpenSSL writes a TLS stream's records once its handshake is done: appended to the
/// stream's pending bytes, which it sends itself with one socket write per frame (see TlsStream).
/// A BIO method of our own rather than a memory BIO: that one clears its whole buffer on every
/// reset.
BIO_METHOD* record_sink_method() {
  static BIO_METHOD* const method = [] {
    BIO_METHOD* m = BIO_meth_new(BIO_get_new_index() | BIO_TYPE_SOURCE_SINK, "fluidcast record sink");
    BIO_meth_set_write_ex(m, [](BIO* bio, const char* data, std::size_t size, std::size_t* written) {
      auto* out = static_cast<std::vector<char>*>(BIO_get_data(bio));
      try {
        out->insert(out->end(), data, data + size);
      } catch (const std::bad_alloc&) {
        return 0;  // SSL_write fails, and the session closes
      }
      *written = size;
      return 1;
    });
    BIO_meth_set_ctrl(m, [](BIO*, int cmd, long, void*) -> long { return cmd == BIO_CTRL_FLUSH ? 1 : 0; });
    BIO_meth_set_create(m, [](BIO* bio) {
      BIO_set_init(bio, 1);
      return 1;
    });
    return m;
  }();
  return method;
}

/// TLS on Asio's SSL stream for the handshake and for reading; writes bypass its engine once the
/// handshake is done. The engine moves bytes through a 17 KB BIO pair, so an 800 KB frame became
/// about 50 records, each copied out of the pair and written by its own async_write_some with its
/// own completion (docs/performance/stream.md). Here SSL_write encrypts the whole frame in one
/// call into the record sink, and the records go out in one asio::async_write on the socket: one
/// copy (OpenSSL's record into the sink) and as few syscalls as the socket buffer allows.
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
  void async_handshake(DoneHandler done) override {
    stream_.async_handshake(role_, [this, done = std::move(done)](const std::error_code& ec) {
      if (!ec) install_record_sink();
      done(ec);
    });
  }
  void async_read_some(asio::mutable_buffer buffer, IoHandler done) override {
    stream_.async_read_some(buffer, std::move(done));
  }
  void async_write(asio::const_buffer buffer, IoHandler done) override {
    if (sink_ == nullptr) {  // no handshake yet: the engine's own path
      asio::async_write(stream_, buffer, std::move(done));
      return;
    }
    if (const std::error_code ec = encrypt(buffer); ec) {
      asio::post(socket().get_executor(), [done = std::move(done), ec] { done(ec, 0); });
      return;
    }
    // While the frame's records are in flight, records OpenSSL writes meanwhile (an alert or a
    // key update while reading) go to stray_ and follow with the next frame. One buffer a
    // connection: two, alternating, left twice the ciphertext to the kernel's copy from memory.
    // (Sealing and writing a frame in pieces of 64-256 KB, to send each while in the cache, cost
    // more: 1.22-1.46x against 1.20-1.23x plain + cipher at 8 clients, docs/performance/stream.md.)
    BIO_set_data(sink_, &stray_);
    asio::async_write(socket(), asio::buffer(records_),
                      [this, size = buffer.size(), done = std::move(done)](const std::error_code& ec, std::size_t) {
                        records_.clear();
                        if (!stray_.empty()) {
                          records_.insert(records_.end(), stray_.begin(), stray_.end());
                          stray_.clear();
                        }
                        BIO_set_data(sink_, &records_);
                        done(ec, ec ? 0 : size);
                      });
  }
  void try_write(asio::const_buffer buffer) override {
    std::error_code ignored;
    stream_.next_layer().non_blocking(true, ignored);
    if (sink_ == nullptr) {
      stream_.write_some(buffer, ignored);
      return;
    }
    // Best effort: not while a frame is in flight (its records must not interleave with these).
    if (BIO_get_data(sink_) != &records_ || encrypt(buffer)) return;
    socket().write_some(asio::buffer(records_), ignored);
    records_.clear();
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

  /// From here on OpenSSL's records go to records_ (the engine has sent the handshake's last
  /// flight: its completion came after the engine's output was written).
  void install_record_sink() {
    sink_ = BIO_new(record_sink_method());
    if (sink_ == nullptr) return;  // out of memory: the engine's path stays
    BIO_set_data(sink_, &records_);
    SSL_set0_wbio(ssl(), sink_);  // the SSL object owns the sink from here
    // Asio's engine asks for partial writes (a record at a time) and for the record buffers to be
    // freed between writes; a frame is sealed whole here, into buffers kept from frame to frame.
    SSL_clear_mode(ssl(), SSL_MODE_ENABLE_PARTIAL_WRITE | SSL_MODE_RELEASE_BUFFERS);
  }

  /// The whole of `buffer` as records appended to the sink's buffer.
  std::error_code encrypt(asio::const_buffer buffer) {
    const auto* data = static_cast<const unsigned char*>(buffer.data());
    std::size_t done = 0;
    ERR_clear_error();
    while (done < buffer.size()) {
      std::size_t written = 0;
      if (SSL_write_ex(ssl(), data + done, buffer.size() - done, &written) != 1) {
        if (const unsigned long reason = ERR_get_error(); reason != 0)
          return {static_cast<int>(reason), asio::error::get_ssl_category()};
        return asio::error::broken_pipe;
      }
      done += written;
    }
    return {};
  }

  std::shared_ptr<asio::ssl::context> context_;
  asio::ssl::stream<asio::ip::tcp::socket> stream_;
  asio::ssl::stream_base::handshake_type role_;
  /// The record sink, once the handshake is done (owned by the SSL object).
  BIO* sink_ = nullptr;
  /// The records of the frame being sealed or in flight, and those OpenSSL writes while it is
  /// in flight.
  std::vector<char> records_, stray_;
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
