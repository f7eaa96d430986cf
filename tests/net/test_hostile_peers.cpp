// Hostile peers over real loopback TCP: each one gets an Error (where the protocol says so) and
// is disconnected, while a good client keeps receiving frames on the same server.
#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "loopback_server.hpp"
#include "net/stream_client.hpp"
#include "raw_peer.hpp"

namespace fluidcast::testing {
namespace {

using namespace std::chrono_literals;
using client::ClientState;
using client::StreamClient;

class HostilePeers : public ::testing::Test {
 protected:
  void start_server(LoopbackOptions options = {}) {
    server_ = std::make_unique<LoopbackServer>(options);
    client::ClientOptions o;
    o.port = server_->port();
    o.client_name = "good";
    o.token = good_token_;
    good_ = std::make_unique<StreamClient>(o);
    good_->start();
    ASSERT_TRUE(good_->wait_for_state(ClientState::streaming, 5s)) << good_->last_disconnect_reason();
    frames_before_ = good_->stats().frames_received;
  }
  // The good client is still streaming and received new frames meanwhile.
  void expect_good_client_unharmed() { fluidcast::testing::expect_good_client_unharmed(*good_, frames_before_); }
  RawPeer peer() { return RawPeer(server_->port()); }
  // After each case (its hostile peers are gone by now): the server holds exactly one session and
  // the broadcaster one subscriber, the good client's. A hostile peer must not leak either.
  void TearDown() override {
    if (server_ && good_) expect_only_the_good_session_left(*server_, good_);
  }

  std::string good_token_;
  std::unique_ptr<LoopbackServer> server_;
  std::unique_ptr<StreamClient> good_;
  std::uint64_t frames_before_ = 0;
};

void expect_error_then_close(RawPeer& p, wire::ErrorCode code, const std::string& text_part) {
  const auto error = p.read_error(3s);
  ASSERT_TRUE(error.has_value()) << "no Error came back";
  EXPECT_EQ(error->first, code) << error->second;
  EXPECT_NE(error->second.find(text_part), std::string::npos) << error->second;
  EXPECT_TRUE(p.wait_closed(3s)) << "the server kept the connection open";
}

std::vector<std::uint8_t> hello_bytes(HelloData hello = {}) {
  const SharedBuffer message = encode_hello(hello);  // keep it alive while copying
  const auto b = message->bytes();
  return {b.begin(), b.end()};
}

TEST_F(HostilePeers, RandomBytes) {
  start_server();
  RawPeer p(server_->port());
  std::mt19937 random(1234);
  std::vector<std::uint8_t> junk(3000);
  for (auto& b : junk) b = static_cast<std::uint8_t>(random());
  junk[3] = 0x7f;  // a length far above the limit
  p.send(junk);
  expect_error_then_close(p, wire::ErrorCode::BadMessage, "exceeds");
  expect_good_client_unharmed();
}

TEST_F(HostilePeers, FourGibLengthPrefix) {
  start_server();
  RawPeer p(server_->port());
  const std::vector<std::uint8_t> prefix{0xff, 0xff, 0xff, 0xff, 1, 2, 3, 4};
  p.send(prefix);
  expect_error_then_close(p, wire::ErrorCode::BadMessage, "exceeds the limit");
  expect_good_client_unharmed();
}

TEST_F(HostilePeers, ValidPrefixGarbageFlatBuffer) {
  start_server();
  RawPeer p(server_->port());
  std::vector<std::uint8_t> bytes{64, 0, 0, 0};
  for (int i = 0; i < 64; ++i) bytes.push_back(static_cast<std::uint8_t>(i * 37 + 11));
  bytes[8] = 'F';  // right identifier, garbage body
  bytes[9] = 'L';
  bytes[10] = 'C';
  bytes[11] = '1';
  p.send(bytes);
  expect_error_then_close(p, wire::ErrorCode::BadMessage, "bad message");
  expect_good_client_unharmed();
}

TEST_F(HostilePeers, WrongIdentifier) {
  start_server();
  RawPeer p(server_->port());
  auto bytes = hello_bytes();
  bytes[8] = 'X';  // the identifier follows the size prefix and the root offset
  p.send(bytes);
  expect_error_then_close(p, wire::ErrorCode::BadMessage, "identifier");
  expect_good_client_unharmed();
}

TEST_F(HostilePeers, WrongProtocolVersionGetsErrorWithText) {
  start_server();
  RawPeer p(server_->port());
  HelloData hello;
  hello.protocol_version = kProtocolVersion + 41;
  p.send(hello_bytes(hello));
  expect_error_then_close(p, wire::ErrorCode::VersionMismatch, "protocol version");
  expect_good_client_unharmed();
}

TEST_F(HostilePeers, NoHelloTimesOut) {
  start_server();
  RawPeer p(server_->port());
  expect_error_then_close(p, wire::ErrorCode::HandshakeTimeout, "no Hello");
  expect_good_client_unharmed();
}

TEST_F(HostilePeers, OneBytePerIntervalTimesOut) {
  start_server();
  RawPeer p(server_->port());
  const auto bytes = hello_bytes();
  // The handshake timeout (400 ms in tests) covers the whole Hello, not each byte.
  std::thread slow([&] {
    for (std::size_t i = 0; i < 8 && i < bytes.size(); ++i) {
      if (!p.send(std::span<const std::uint8_t>(&bytes[i], 1))) return;
      std::this_thread::sleep_for(100ms);
    }
  });
  expect_error_then_close(p, wire::ErrorCode::HandshakeTimeout, "no Hello");
  slow.join();
  expect_good_client_unharmed();
}

TEST_F(HostilePeers, MoreConnectionsThanMaxClientsGetServerFull) {
  LoopbackOptions options;
  options.server.max_clients = 2;
  start_server(options);
  RawPeer second(server_->port());
  HelloData hello;
  hello.client_name = "second";
  second.send(hello_bytes(hello));
  const auto welcome = second.read_message(3s);
  ASSERT_TRUE(welcome.has_value());
  EXPECT_EQ(message_root(*welcome)->payload_type(), wire::Payload::Welcome);
  RawPeer third(server_->port());
  expect_error_then_close(third, wire::ErrorCode::ServerFull, "server full");
  expect_good_client_unharmed();
  EXPECT_EQ(server_->server().counters().rejected_full, 1u);
}

TEST_F(HostilePeers, HalfClosedSocketIsClosed) {
  start_server();
  RawPeer p(server_->port());
  p.shutdown_send();
  EXPECT_TRUE(p.wait_closed(3s));
  expect_good_client_unharmed();
}

TEST_F(HostilePeers, WrongOrMissingTokenIsUnauthorized) {
  good_token_ = "correct horse";
  LoopbackOptions options;
  options.server.session.token = good_token_;
  start_server(options);
  {
    RawPeer p(server_->port());
    HelloData hello;
    hello.token = "correct hors3";
    p.send(hello_bytes(hello));
    expect_error_then_close(p, wire::ErrorCode::Unauthorized, "token is wrong");
  }
  {
    RawPeer p(server_->port());
    p.send(hello_bytes());
    expect_error_then_close(p, wire::ErrorCode::Unauthorized, "requires a token");
  }
  client::ClientOptions o;
  o.port = server_->port();
  o.token = "nope";
  StreamClient refused(o);
  refused.start();
  EXPECT_TRUE(refused.wait_for_state(ClientState::rejected, 3s));
  ASSERT_TRUE(refused.last_server_error().has_value());
  EXPECT_EQ(refused.last_server_error()->code, wire::ErrorCode::Unauthorized);
  expect_good_client_unharmed();
}

TEST_F(HostilePeers, MessageOtherThanHelloFirst) {
  start_server();
  RawPeer p(server_->port());
  p.send(encode_control(wire::ControlAction::Pause));
  expect_error_then_close(p, wire::ErrorCode::UnexpectedMessage, "expected Hello");
  expect_good_client_unharmed();
}

}  // namespace
}  // namespace fluidcast::testing
