// TLS end to end: the real server and the real headless client, with a relay on loopback between
// them that keeps every byte it forwards. Over plain TCP the relay sees the token and the particle
// bytes (the check can find them); over TLS it sees neither, and the client still gets every frame.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <thread>

#include "e2e_support.hpp"
#include "mcap/recording_reader.hpp"
#include "protocol/message_parser.hpp"
#include "test_certificates.hpp"

namespace fluidcast::testing {
namespace {

using namespace std::chrono_literals;

/// Accepts connections on a free loopback port, connects each to `target_port`, and forwards
/// bytes both ways until either side closes, keeping a copy of all of them.
class Relay {
 public:
  explicit Relay(std::uint16_t target_port) : target_port_(target_port) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof address;
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&address), length) != 0 || ::listen(listen_fd_, 8) != 0 ||
        ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length) != 0)
      ADD_FAILURE() << "relay: cannot listen";
    port_ = ntohs(address.sin_port);
    acceptor_ = std::thread([this] { accept_loop(); });
  }
  ~Relay() {
    stop_ = true;
    acceptor_.join();
    for (auto& t : pumps_) t.join();
    ::close(listen_fd_);
  }
  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] std::vector<std::uint8_t> captured() const {
    const std::lock_guard lock(mutex_);
    return captured_;
  }

 private:
  void accept_loop() {
    while (!stop_) {
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const int client = ::accept(listen_fd_, nullptr, nullptr);
      if (client < 0) continue;
      const int server = ::socket(AF_INET, SOCK_STREAM, 0);
      sockaddr_in target{};
      target.sin_family = AF_INET;
      target.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      target.sin_port = htons(target_port_);
      if (::connect(server, reinterpret_cast<sockaddr*>(&target), sizeof target) != 0) {
        ::close(client);
        ::close(server);
        continue;
      }
      pumps_.emplace_back([this, client, server] { pump(client, server); });
    }
  }
  void pump(int a, int b) {
    std::vector<std::uint8_t> chunk(64 * 1024);
    bool open = true;
    while (open && !stop_) {
      pollfd p[2] = {{a, POLLIN, 0}, {b, POLLIN, 0}};
      if (::poll(p, 2, 50) <= 0) continue;
      for (int side = 0; side < 2 && open; ++side) {
        if ((p[side].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
        const int from = side == 0 ? a : b, to = side == 0 ? b : a;
        const ssize_t n = ::read(from, chunk.data(), chunk.size());
        if (n <= 0) {
          open = false;
          break;
        }
        {
          const std::lock_guard lock(mutex_);
          captured_.insert(captured_.end(), chunk.begin(), chunk.begin() + n);
        }
        for (ssize_t sent = 0; sent < n;) {
          // MSG_NOSIGNAL: a side that closed first must end this pump, not the test process.
          const ssize_t m = ::send(to, chunk.data() + sent, static_cast<std::size_t>(n - sent), MSG_NOSIGNAL);
          if (m <= 0) {
            open = false;
            break;
          }
          sent += m;
        }
      }
    }
    ::close(a);
    ::close(b);
  }

  std::uint16_t target_port_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread acceptor_;
  std::vector<std::thread> pumps_;
  mutable std::mutex mutex_;
  std::vector<std::uint8_t> captured_;
};

bool contains(const std::vector<std::uint8_t>& haystack, std::span<const std::uint8_t> needle) {
  return std::search(haystack.begin(), haystack.end(),
                     std::boyer_moore_searcher(needle.begin(), needle.end())) != haystack.end();
}

struct RelayedRun {
  std::vector<std::uint8_t> wire;
  std::size_t frames = 0;
  // 32-byte pieces of the recorded frames' particle arrays (what the client decoded).
  std::vector<std::vector<std::uint8_t>> particle_pieces;
};

// Server (synthetic scene, token) -> relay -> headless client recording what it receives.
RelayedRun stream_through_relay(const std::string& dir, const std::string& token_file, const std::vector<std::string>& server_tls,
                         const std::vector<std::string>& client_tls) {
  RelayedRun run;
  std::vector<std::string> server_args{"--scene", "synthetic:2000", "--token-file", token_file};
  server_args.insert(server_args.end(), server_tls.begin(), server_tls.end());
  std::uint16_t port = 0;
  auto server = start_server(server_args, port);
  if (port == 0) {
    ADD_FAILURE() << server->output();
    return run;
  }
  Relay relay(port);
  const std::string recording = dir + "/received.mcap";
  std::vector<std::string> client_args{"--connect", "127.0.0.1:" + std::to_string(relay.port()), "--token-file",
                                       token_file, "--frames", "60", "--record", recording};
  client_args.insert(client_args.end(), client_tls.begin(), client_tls.end());
  const auto client = run_program(FLUIDCAST_HEADLESS_EXE, client_args, 120s, headless_env());
  EXPECT_EQ(client.exit_code, 0) << client.output;
  server->signal(SIGTERM);
  (void)server->wait_exit(5s);
  run.wire = relay.captured();
  mcap::RecordingReader reader(recording);
  run.frames = reader.frame_count();
  for (std::size_t i = 0; i < reader.frame_count(); i += 6) {
    const auto recorded = reader.read_frame(i);
    const auto* frame = message_root(recorded.message->bytes())->payload_as_Frame();
    if (frame == nullptr || frame->particles_q16() == nullptr) continue;
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(frame->particles_q16()->Data());
    const std::size_t size = frame->particles_q16()->size() * sizeof(wire::ParticleQ16);
    for (std::size_t offset = 0; offset + 32 <= size; offset += size / 5)
      run.particle_pieces.emplace_back(bytes + offset, bytes + offset + 32);
  }
  return run;
}

TEST(EndToEnd, TlsStreamHidesTokenAndParticlesFromThePath) {
  const std::string certs = test_certificates();
  ASSERT_FALSE(certs.empty());
  const std::string dir = scratch_dir();
  const std::string token = "e2e-token-5f1c9a7b3d";
  const std::string token_file = dir + "/token";
  std::ofstream(token_file) << token << "\n";
  const std::vector<std::uint8_t> token_bytes(token.begin(), token.end());

  // The control: in clear text, the relay's copy holds the token and the particles.
  std::filesystem::create_directories(dir + "/plain");
  const RelayedRun plain = stream_through_relay(dir + "/plain", token_file, {}, {});
  ASSERT_GE(plain.frames, 60u);
  ASSERT_FALSE(plain.particle_pieces.empty());
  EXPECT_TRUE(contains(plain.wire, token_bytes));
  for (const auto& piece : plain.particle_pieces) EXPECT_TRUE(contains(plain.wire, piece));

  std::filesystem::create_directories(dir + "/tls");
  const RelayedRun tls = stream_through_relay(dir + "/tls", token_file,
                                       {"--tls-cert", certs + "/server.pem", "--tls-key", certs + "/server.key"},
                                       {"--tls-ca", certs + "/ca.pem"});
  EXPECT_GE(tls.frames, 60u);
  ASSERT_FALSE(tls.particle_pieces.empty());
  // As many bytes crossed (the frames, encrypted), but none of them readable.
  EXPECT_GT(tls.wire.size(), plain.wire.size() / 2);
  EXPECT_FALSE(contains(tls.wire, token_bytes)) << "the token crossed in clear text";
  std::size_t found = 0;
  for (const auto& piece : tls.particle_pieces) found += contains(tls.wire, piece) ? 1 : 0;
  EXPECT_EQ(found, 0u) << "of " << tls.particle_pieces.size() << " pieces of particle data";
  // The TLS record header is what a TLS stream starts with.
  ASSERT_GE(tls.wire.size(), 3u);
  EXPECT_EQ(tls.wire[0], 0x16);
}

}  // namespace
}  // namespace fluidcast::testing
