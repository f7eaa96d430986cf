#pragma once
/// One connection's bytes, plain TCP or TLS over it. The server's Session and the StreamClient
/// are written once against this face: the queues, framing and timers do not know which it is.
/// Like the socket underneath, a stream allows one read and one write in flight at a time, both
/// started from the same strand.

#include <asio/buffer.hpp>
#include <asio/ip/tcp.hpp>
#include <asio/ssl/context.hpp>
#include <asio/ssl/stream_base.hpp>
#include <functional>
#include <memory>
#include <string>
#include <system_error>

namespace fluidcast::transport {

using IoHandler = std::function<void(const std::error_code&, std::size_t)>;
using DoneHandler = std::function<void(const std::error_code&)>;

class ByteStream {
 public:
  virtual ~ByteStream() = default;

  /// The TCP socket underneath (options, endpoints, executor).
  [[nodiscard]] virtual asio::ip::tcp::socket& socket() = 0;
  [[nodiscard]] virtual bool encrypted() const = 0;
  /// TLS: the handshake (as server or client, fixed at creation); plain: completes at once.
  virtual void async_handshake(DoneHandler done) = 0;
  virtual void async_read_some(asio::mutable_buffer buffer, IoHandler done) = 0;
  /// Writes all of `buffer`.
  virtual void async_write(asio::const_buffer buffer, IoHandler done) = 0;
  /// Best effort and never blocking: writes what fits in the socket now (a client's Bye on stop).
  virtual void try_write(asio::const_buffer buffer) = 0;
  /// "TLSv1.3, TLS_AES_256_GCM_SHA384" once the handshake is done; "plain TCP".
  [[nodiscard]] virtual std::string description() const = 0;
  /// A failed handshake or I/O error in words: OpenSSL's reason, and which certificate check
  /// failed ("certificate has expired", "hostname mismatch", ...).
  [[nodiscard]] virtual std::string explain(const std::error_code& ec) const;
  /// The peer's certificate subject (TLS with a verified peer certificate), else empty.
  [[nodiscard]] virtual std::string peer_subject() const { return {}; }

  /// Shuts the socket down and closes it. TLS sends no close_notify: nothing waits for a peer
  /// that may never answer, and the peer reads the end as a truncated stream.
  void close();
};

/// Plain TCP.
[[nodiscard]] std::unique_ptr<ByteStream> make_plain_stream(asio::ip::tcp::socket socket);

/// TLS over `socket` with `context` (see tls_context.hpp). A client passes the host name (or IP
/// address) it connected to: the server's certificate must carry it, and a name is sent as SNI;
/// with a context that verifies nothing (--tls-insecure) the name is only sent.
[[nodiscard]] std::unique_ptr<ByteStream> make_tls_stream(asio::ip::tcp::socket socket,
                                                          std::shared_ptr<asio::ssl::context> context,
                                                          asio::ssl::stream_base::handshake_type role,
                                                          const std::string& peer_host = {});

/// The same on a new, unconnected socket (a client connects it through socket()).
[[nodiscard]] std::unique_ptr<ByteStream> make_plain_stream(const asio::any_io_executor& executor);
[[nodiscard]] std::unique_ptr<ByteStream> make_tls_stream(const asio::any_io_executor& executor,
                                                          std::shared_ptr<asio::ssl::context> context,
                                                          asio::ssl::stream_base::handshake_type role,
                                                          const std::string& peer_host = {});

/// True when `ec` is the end of a TLS stream without close_notify: the peer closed the
/// connection (as fluidcast peers do).
[[nodiscard]] bool is_truncation(const std::error_code& ec);
/// True when `ec` comes from TLS itself (a handshake, certificate or record failure), not
/// from the socket underneath.
[[nodiscard]] bool is_tls_failure(const std::error_code& ec);

/// The first bytes of a TLS connection: a handshake record of TLS 1.0..1.3 (0x16 0x03 0x0?).
/// `n` < 3 answers whether what is there could still become one.
[[nodiscard]] bool looks_like_tls(const unsigned char* bytes, std::size_t n);

}  // namespace fluidcast::transport
