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
