// TLS over real loopback TCP, with the certificates of scripts/make-test-cert: a client that
// trusts the wrong CA, a server whose certificate expired or names another host, plain TCP on the
// TLS port and TLS on a plain one, a handshake that stops half way, a client certificate missing
// where mutual TLS is required. Each is refused on both sides with a reason that says what
// failed, within the handshake timeout, while a good client keeps streaming; no session or
// subscriber is left behind.
#include <gtest/gtest.h>

#include <openssl/bio.h>
#include <openssl/ssl.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <thread>

#include "loopback_server.hpp"
#include "net/stream_client.hpp"
#include "raw_peer.hpp"
#include "test_certificates.hpp"
#include "transport/tls_context.hpp"

namespace fluidcast::testing {
namespace {

using namespace std::chrono_literals;
using client::ClientState;
using client::StreamClient;

// What the servers log, to check their side of each refusal.
std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> log_sink() {
  static const auto sink = [] {
    auto s = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(2000);
    spdlog::default_logger()->sinks().push_back(s);
    return s;
  }();
  return sink;
}

bool server_logged(const std::string& text, std::chrono::milliseconds timeout = 3s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  do {
    for (const auto& line : log_sink()->last_formatted())
      if (line.find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(10ms);
  } while (std::chrono::steady_clock::now() < deadline);
  return false;
}

std::string logged_lines() {
  std::string all;
  for (const auto& line : log_sink()->last_formatted(40)) all += line;
  return all;
}

// The first bytes a real TLS client sends: its ClientHello, made with memory BIOs.
std::vector<std::uint8_t> client_hello() {
  SSL_CTX* context = SSL_CTX_new(TLS_client_method());
  SSL* ssl = SSL_new(context);
  BIO* in = BIO_new(BIO_s_mem());
  BIO* out = BIO_new(BIO_s_mem());
  SSL_set_bio(ssl, in, out);
  (void)SSL_connect(ssl);  // wants to read the ServerHello next
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(BIO_ctrl_pending(out)));
  const int n = BIO_read(out, bytes.data(), static_cast<int>(bytes.size()));
  bytes.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  SSL_free(ssl);
  SSL_CTX_free(context);
  return bytes;
}

class Tls : public ::testing::Test {
 protected:
  void SetUp() override {
    (void)log_sink();
    certs_ = test_certificates();
    ASSERT_FALSE(certs_.empty());
  }

  std::string file(const std::string& name) const { return certs_ + "/" + name; }

  LoopbackOptions tls_server(const std::string& cert = "server", const std::string& client_ca = {}) const {
    LoopbackOptions o;
    o.server.tls.cert_file = file(cert + ".pem");
    o.server.tls.key_file = file(cert + ".key");
    if (!client_ca.empty()) o.server.tls.client_ca_file = file(client_ca);
    return o;
  }

  client::ClientOptions tls_client(std::uint16_t port, const std::string& ca = "ca.pem",
                                   const std::string& host = "127.0.0.1") const {
    client::ClientOptions o;
    o.host = host;
    o.port = port;
    o.tls.enabled = true;
    o.tls.ca_file = file(ca);
    o.reconnect.enabled = false;
    return o;
  }

  // The server under test with one good TLS client streaming from it.
  void start_server(LoopbackOptions options, client::ClientOptions good = {}) {
    handshake_timeout_ = options.server.session.handshake_timeout;
    server_ = std::make_unique<LoopbackServer>(options);
    if (!good.tls.enabled) good = tls_client(server_->port());
    good.port = server_->port();
    good.client_name = "good";
    good_ = std::make_unique<StreamClient>(good);
    good_->start();
    ASSERT_TRUE(good_->wait_for_state(ClientState::streaming, 5s)) << good_->last_disconnect_reason();
    frames_before_ = good_->stats().frames_received;
  }

  // A client that must be refused for good (no retry): its reason, after checking that the
  // refusal came within the handshake timeout.
  std::string refused(client::ClientOptions options) {
    StreamClient bad(options);
    const auto t0 = std::chrono::steady_clock::now();
    bad.start();
    EXPECT_TRUE(bad.wait_for_state(ClientState::rejected, handshake_timeout_ + 1s))
        << client::state_name(bad.state()) << ": " << bad.last_disconnect_reason();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, handshake_timeout_ + 1s);
    EXPECT_EQ(bad.stats().frames_received, 0u);
    return bad.last_disconnect_reason();
  }

  void expect_good_client_unharmed() { fluidcast::testing::expect_good_client_unharmed(*good_, frames_before_); }

  // As for the hostile peers: one session (the good client's) until it goes, then none.
  void TearDown() override {
    if (server_ && good_) expect_only_the_good_session_left(*server_, good_);
  }

  std::string certs_;
  std::chrono::milliseconds handshake_timeout_{400};
  std::unique_ptr<LoopbackServer> server_;
  std::unique_ptr<StreamClient> good_;
  std::uint64_t frames_before_ = 0;
};

TEST_F(Tls, StreamsFramesOverTls) {
  start_server(tls_server());
  expect_good_client_unharmed();
  EXPECT_EQ(good_->stats().sequence_gaps, 0u);
}

// The server measures the AEADs at start and prefers the fastest: the good client (OpenSSL's
// default offer, TLS_AES_256_GCM_SHA384 first) gets the suite the server logged first.
TEST_F(Tls, TheServerChoosesTheAeadItMeasuredFastest) {
  start_server(tls_server());
  std::string preferred;
  for (const auto& line : log_sink()->last_formatted()) {
    const auto at = line.find("the server prefers the fastest AEAD here: ");
    if (at != std::string::npos) {
      preferred = line.substr(at + 42);
      preferred = preferred.substr(0, preferred.find(' '));
    }
  }
  ASSERT_FALSE(preferred.empty()) << logged_lines();
  EXPECT_NE(good_->stats().transport.find(preferred), std::string::npos)
      << good_->stats().transport << " against the preferred " << preferred;
  EXPECT_NE(good_->stats().transport.find("TLSv1.3"), std::string::npos) << good_->stats().transport;
  expect_good_client_unharmed();
}

// A TLS peer of our own, over a blocking socket: the handshake, then whatever a test sends.
class TlsPeer {
 public:
  explicit TlsPeer(std::uint16_t port) {
    context_ = SSL_CTX_new(TLS_client_method());
    SSL_CTX_set_verify(context_, SSL_VERIFY_NONE, nullptr);
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    timeval timeout{3, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
    ssl_ = SSL_new(context_);
    SSL_set_fd(ssl_, fd_);
    if (connected_) connected_ = SSL_connect(ssl_) == 1;
  }
  ~TlsPeer() {
    SSL_free(ssl_);
    SSL_CTX_free(context_);
    if (fd_ >= 0) ::close(fd_);
  }
  TlsPeer(const TlsPeer&) = delete;
  TlsPeer& operator=(const TlsPeer&) = delete;
  [[nodiscard]] bool handshaken() const { return connected_; }
  /// Bytes on the socket itself, past TLS.
  void send_raw(const std::vector<std::uint8_t>& bytes) { (void)::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL); }
  /// Bytes as TLS application data.
  void send_sealed(const std::vector<std::uint8_t>& bytes) { (void)SSL_write(ssl_, bytes.data(), static_cast<int>(bytes.size())); }
  /// Reads (and drops) until the server ends the connection; false if it is still open after 3 s.
  bool closed_by_server() {
    std::vector<std::uint8_t> chunk(1 << 16);
    const auto deadline = std::chrono::steady_clock::now() + 3s;
    while (std::chrono::steady_clock::now() < deadline) {
      const int n = SSL_read(ssl_, chunk.data(), static_cast<int>(chunk.size()));
      if (n > 0) continue;
      const int error = SSL_get_error(ssl_, n);
      if (error == SSL_ERROR_WANT_READ && (errno == EAGAIN || errno == EWOULDBLOCK)) return false;  // 3 s, nothing
      return true;
    }
    return false;
  }

 private:
  SSL_CTX* context_ = nullptr;
  SSL* ssl_ = nullptr;
  int fd_ = -1;
  bool connected_ = false;
};

// Hostile peers on the TLS port, after a good handshake: a record that is not TLS's (forged
// bytes on the socket: its tag does not verify), and sealed records that are not fluidcast's
// (a length no message has). Each is closed by the server; the good client streams on.
TEST_F(Tls, HostilePeersPastTheHandshakeAreClosed) {
  start_server(tls_server());
  {
    TlsPeer forged(server_->port());
    ASSERT_TRUE(forged.handshaken());
    std::vector<std::uint8_t> record{0x17, 0x03, 0x03, 0x00, 0x40};
    record.resize(5 + 0x40, 0xa5);
    forged.send_raw(record);
    EXPECT_TRUE(forged.closed_by_server()) << "a forged record was not refused";
  }
  {
    TlsPeer junk(server_->port());
    ASSERT_TRUE(junk.handshaken());
    junk.send_sealed(std::vector<std::uint8_t>(4096, 0xff));
    EXPECT_TRUE(junk.closed_by_server()) << "sealed junk was not refused";
  }
  expect_good_client_unharmed();
}

TEST_F(Tls, ClientTrustingAnotherCaIsRefusedOnBothSides) {
  start_server(tls_server());
  const std::string why = refused(tls_client(server_->port(), "other-ca.pem"));
  EXPECT_NE(why.find("TLS handshake"), std::string::npos) << why;
  EXPECT_NE(why.find("unable to get local issuer certificate"), std::string::npos) << why;
  EXPECT_TRUE(server_logged("TLS handshake failed: tlsv1 alert unknown ca")) << logged_lines();
  expect_good_client_unharmed();
}

TEST_F(Tls, ExpiredServerCertificateIsRefused) {
  start_server(tls_server());
  const LoopbackServer expired(tls_server("expired"));
  EXPECT_TRUE(server_logged("the certificate has expired")) << logged_lines();  // said at start
  const std::string why = refused(tls_client(expired.port()));
  EXPECT_NE(why.find("certificate has expired"), std::string::npos) << why;
  EXPECT_TRUE(server_logged("alert certificate expired")) << logged_lines();
  expect_good_client_unharmed();
}

TEST_F(Tls, CertificateForAnotherHostIsRefused) {
  start_server(tls_server());
  const LoopbackServer elsewhere(tls_server("wrong-host"));
  const std::string by_address = refused(tls_client(elsewhere.port(), "ca.pem", "127.0.0.1"));
  EXPECT_NE(by_address.find("IP address mismatch"), std::string::npos) << by_address;
  const std::string by_name = refused(tls_client(elsewhere.port(), "ca.pem", "localhost"));
  EXPECT_NE(by_name.find("hostname mismatch"), std::string::npos) << by_name;
  EXPECT_TRUE(server_logged("alert bad certificate")) << logged_lines();
  // The good server's certificate carries both loopback names.
  client::ClientOptions by_localhost = tls_client(server_->port(), "ca.pem", "localhost");
  StreamClient fine(by_localhost);
  fine.start();
  EXPECT_TRUE(fine.wait_for_state(ClientState::streaming, 5s)) << fine.last_disconnect_reason();
  fine.stop();
  expect_good_client_unharmed();
}

TEST_F(Tls, PlainTcpOnTheTlsPortGetsAPlainErrorItCanRead) {
  start_server(tls_server());
  client::ClientOptions plain;
  plain.port = server_->port();
  plain.reconnect.enabled = false;
  StreamClient bad(plain);
  bad.start();
  ASSERT_TRUE(bad.wait_for_state(ClientState::rejected, handshake_timeout_ + 1s)) << bad.last_disconnect_reason();
  const auto error = bad.last_server_error();
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->code, wire::ErrorCode::TlsRequired);
  EXPECT_NE(error->message.find("--tls"), std::string::npos) << error->message;
  bad.stop();
  EXPECT_TRUE(server_logged("plain TCP on the TLS port")) << logged_lines();
  // A raw peer too, byte by byte: the answer is a plain fluidcast Error, then the close.
  RawPeer peer(server_->port());
  const SharedBuffer hello = encode_hello({});
  peer.send(hello);
  const auto raw_error = peer.read_error(3s);
  ASSERT_TRUE(raw_error.has_value());
  EXPECT_EQ(raw_error->first, wire::ErrorCode::TlsRequired);
  EXPECT_TRUE(peer.wait_closed(3s));
  expect_good_client_unharmed();
}

TEST_F(Tls, TlsToAPlainPortIsNamedOnBothSides) {
  start_server(tls_server());
  LoopbackOptions plain_options;
  const LoopbackServer plain(plain_options);
  const std::string why = refused(tls_client(plain.port()));
  EXPECT_NE(why.find("wrong version number"), std::string::npos) << why;
  EXPECT_NE(why.find("--tls-cert"), std::string::npos) << why;
  EXPECT_TRUE(server_logged("the client speaks TLS, but this server is plain TCP")) << logged_lines();
  expect_good_client_unharmed();
}

TEST_F(Tls, HandshakeThatStopsHalfWayIsClosedByTheHandshakeTimeout) {
  start_server(tls_server());
  const auto hello = client_hello();
  ASSERT_GT(hello.size(), 100u);
  ASSERT_TRUE(transport::looks_like_tls(hello.data(), 3));
  for (const std::size_t sent : {hello.size() / 2, std::size_t{2}}) {  // half a ClientHello; half a record header
    RawPeer peer(server_->port());
    const auto t0 = std::chrono::steady_clock::now();
    peer.send(std::span<const std::uint8_t>(hello.data(), sent));
    EXPECT_TRUE(peer.wait_closed(handshake_timeout_ + 1s)) << sent << " bytes: the server kept the connection open";
    const auto waited = std::chrono::steady_clock::now() - t0;
    EXPECT_GE(waited, handshake_timeout_ - 50ms) << sent << " bytes: closed before the timeout";
    EXPECT_LT(waited, handshake_timeout_ + 1s);
  }
  EXPECT_TRUE(server_logged("no TLS handshake within 400 ms")) << logged_lines();
  expect_good_client_unharmed();
}

TEST_F(Tls, MutualTlsRefusesAClientWithoutCertificate) {
  client::ClientOptions with_certificate;
  with_certificate.tls.enabled = true;
  with_certificate.tls.ca_file = file("ca.pem");
  with_certificate.tls.cert_file = file("client.pem");
  with_certificate.tls.key_file = file("client.key");
  start_server(tls_server("server", "ca.pem"), with_certificate);
  const std::string why = refused(tls_client(server_->port()));
  EXPECT_NE(why.find("certificate required"), std::string::npos) << why;
  EXPECT_TRUE(server_logged("peer did not return a certificate")) << logged_lines();
  // A certificate from another CA is no better.
  client::ClientOptions foreign = tls_client(server_->port());
  foreign.tls.cert_file = file("other-ca-server.pem");
  foreign.tls.key_file = file("other-ca-server.key");
  const std::string foreign_why = refused(foreign);
  EXPECT_NE(foreign_why.find("unknown ca"), std::string::npos) << foreign_why;
  expect_good_client_unharmed();
}

// The message `load` threw, or "(nothing thrown)".
template <class Load>
std::string refusal(Load&& load) {
  try {
    load();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST_F(Tls, FilesThatDoNotLoadAreNamed) {
  transport::TlsServerConfig server;
  const auto load_server = [&] { (void)transport::make_server_context(server); };
  server.cert_file = file("server.pem");
  server.key_file = "/nonexistent/server.key";
  const std::string missing_key = refusal(load_server);
  EXPECT_NE(missing_key.find("--tls-key /nonexistent/server.key"), std::string::npos) << missing_key;
  server.key_file = file("client.key");  // another certificate's key
  const std::string wrong_key = refusal(load_server);
  EXPECT_NE(wrong_key.find("is not the key of --tls-cert"), std::string::npos) << wrong_key;
  server.cert_file = file("server.key");  // a key where a certificate belongs
  server.key_file = file("server.key");
  EXPECT_THROW(load_server(), std::runtime_error);
  const std::string missing_ca = refusal([&] { StreamClient c(tls_client(1, "nope.pem")); });
  EXPECT_NE(missing_ca.find("--tls-ca " + file("nope.pem")), std::string::npos) << missing_ca;
}

}  // namespace
}  // namespace fluidcast::testing
