// The real fluidcast-server program: it prints its address, streams to a client, says Bye on
// SIGTERM and exits 0 within 2 s; bad flags get a clear error and a non-zero exit.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "net/stream_client.hpp"

namespace fluidcast::testing {
namespace {

using namespace std::chrono_literals;
using client::ClientState;

/// A child process with its stdout and stderr on one pipe.
class ServerProcess {
 public:
  explicit ServerProcess(std::vector<std::string> args) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe() failed");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      ::dup2(fds[1], 2);
      ::close(fds[0]);
      ::close(fds[1]);
      std::vector<char*> argv;
      std::string exe = FLUIDCAST_SERVER_EXE;
      argv.push_back(exe.data());
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(exe.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    out_ = fds[0];
  }
  ~ServerProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    ::close(out_);
  }
  // Reads output until it holds `text`; returns the rest of that line (or nothing on timeout).
  std::optional<std::string> wait_for_output(const std::string& text, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (const auto at = output_.find(text); at != std::string::npos) {
        const auto start = at + text.size();
        const auto end = output_.find('\n', start);
        if (end != std::string::npos) return output_.substr(start, end - start);
      }
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      pollfd p{out_, POLLIN, 0};
      if (::poll(&p, 1, 50) > 0) {
        char buffer[4096];
        const auto n = ::read(out_, buffer, sizeof buffer);
        if (n <= 0) {
          if (output_.find(text) == std::string::npos) return std::nullopt;
          output_ += '\n';  // the last line, unterminated
          continue;
        }
        output_.append(buffer, static_cast<std::size_t>(n));
      }
    }
  }
  void signal(int sig) { ::kill(pid_, sig); }
  // The exit code, or nothing if it did not exit within the timeout.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(10ms);
    }
    return std::nullopt;
  }
  [[nodiscard]] const std::string& output() const { return output_; }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  bool exited_ = false;
  std::string output_;
};

TEST(ServerProcess, StreamsThenSaysByeAndExitsZeroOnSigterm) {
  const std::string stats_path = std::string(FLUIDCAST_BINARY_DIR) + "/test_server_process_stats.jsonl";
  std::remove(stats_path.c_str());
  ServerProcess server({"--scene", "synthetic:500", "--port", "0", "--stats-interval", "0.5",
                        "--stats-json", stats_path});
  const auto port = server.wait_for_output("listening on 127.0.0.1:", 10s);
  ASSERT_TRUE(port.has_value()) << server.output();
  EXPECT_NE(server.output().find("500 particles"), std::string::npos) << server.output();
  EXPECT_NE(server.output().find("fluidcast-viewer --connect 127.0.0.1:" + *port), std::string::npos);

  client::ClientOptions o;
  o.port = static_cast<std::uint16_t>(std::stoi(*port));
  o.reconnect.enabled = false;
  client::StreamClient client(o);
  client.start();
  ASSERT_TRUE(client.wait_for_state(ClientState::streaming, 5s)) << client.last_disconnect_reason();
  EXPECT_EQ(client.scene_info()->scene_name, "synthetic:500");
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (client.stats().frames_received < 10 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  EXPECT_GE(client.stats().frames_received, 10u);
  EXPECT_TRUE(server.wait_for_output("clients 1", 5s).has_value()) << server.output();

  server.signal(SIGTERM);
  const auto code = server.wait_exit(2s);
  ASSERT_TRUE(code.has_value()) << "still running 2 s after SIGTERM";
  EXPECT_EQ(*code, 0);
  EXPECT_TRUE(client.wait_for_state(ClientState::server_gone, 2s));
  ASSERT_TRUE(client.bye_reason().has_value());
  EXPECT_NE(client.bye_reason()->find("SIGTERM"), std::string::npos);

  // --stats-json: one JSON object per line, the same figures as the stats line.
  std::ifstream stats(stats_path);
  std::string line;
  int lines = 0;
  std::size_t most_clients = 0;
  while (std::getline(stats, line)) {
    const auto j = nlohmann::json::parse(line);
    ++lines;
    most_clients = std::max(most_clients, j.at("clients").get<std::size_t>());
    EXPECT_GE(j.at("real_time_factor").get<double>(), 0.0);
    EXPECT_TRUE(j.contains("megabytes_per_second") && j.contains("drops") && j.contains("steps_per_second"));
  }
  EXPECT_GE(lines, 1);
  EXPECT_EQ(most_clients, 1u);
}

TEST(ServerProcess, NonLoopbackBindWithoutTokenIsRefused) {
  ServerProcess server({"--bind", "0.0.0.0", "--port", "0"});
  const auto code = server.wait_exit(5s);
  ASSERT_TRUE(code.has_value());
  EXPECT_NE(*code, 0);
  (void)server.wait_for_output("token", 1s);
  EXPECT_NE(server.output().find("--token-file"), std::string::npos) << server.output();
}

TEST(ServerProcess, BadSceneAndMissingTokenFileAreNamed) {
  {
    ServerProcess server({"--scene", "synthetic:abc", "--port", "0"});
    ASSERT_EQ(server.wait_exit(5s), std::optional<int>(2));
    (void)server.wait_for_output("synthetic:abc", 1s);
    EXPECT_NE(server.output().find("synthetic:abc"), std::string::npos) << server.output();
  }
  {
    ServerProcess server({"--token-file", "/nonexistent/token", "--port", "0"});
    ASSERT_EQ(server.wait_exit(5s), std::optional<int>(2));
    (void)server.wait_for_output("/nonexistent/token", 1s);
    EXPECT_NE(server.output().find("/nonexistent/token"), std::string::npos) << server.output();
  }
}

}  // namespace
}  // namespace fluidcast::testing
