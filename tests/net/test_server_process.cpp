// The real fluidcast-server program: it prints its address, streams to a client, says Bye on
// SIGTERM and exits 0 within 2 s; bad flags get a clear error and a non-zero exit.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "test_certificates.hpp"
#include "net/stream_client.hpp"

namespace fluidcast::testing {
namespace {

using namespace std::chrono_literals;
using client::ClientState;

/// The real fluidcast-server as a child process (stdout and stderr captured together).
class ServerProcess : public ChildProcess {
 public:
  explicit ServerProcess(std::vector<std::string> args)
      : ChildProcess(FLUIDCAST_SERVER_EXE, std::move(args)) {}
  /// The port of "listening on 127.0.0.1:PORT (plain TCP|TLS...)".
  std::optional<std::string> wait_for_port(std::chrono::milliseconds timeout) {
    auto line = wait_for_output("listening on 127.0.0.1:", timeout);
    if (line) line = line->substr(0, line->find(' '));
    return line;
  }
};

// A client of the server listening on `port` (as printed) that does not reconnect.
client::ClientOptions one_shot_client(const std::string& port) {
  client::ClientOptions o;
  o.port = static_cast<std::uint16_t>(std::stoi(port));
  o.reconnect.enabled = false;
  return o;
}

TEST(ServerProcess, StreamsThenSaysByeAndExitsZeroOnSigterm) {
  const std::string stats_path = std::string(FLUIDCAST_BINARY_DIR) + "/test_server_process_stats.jsonl";
  std::remove(stats_path.c_str());
  ServerProcess server({"--scene", "synthetic:500", "--port", "0", "--stats-interval", "0.5",
                        "--stats-json", stats_path});
  const auto port = server.wait_for_port(10s);
  ASSERT_TRUE(port.has_value()) << server.output();
  EXPECT_NE(server.output().find("500 particles"), std::string::npos) << server.output();
  EXPECT_NE(server.output().find("fluidcast-viewer --connect 127.0.0.1:" + *port), std::string::npos);

  client::StreamClient client(one_shot_client(*port));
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

// The real server on the built-in dam break: its stats JSON says which solver runs and what it did.
TEST(ServerProcess, StatsReportTheSolver) {
  const std::string stats_path = std::string(FLUIDCAST_BINARY_DIR) + "/test_server_process_solver_stats.jsonl";
  std::remove(stats_path.c_str());
  ServerProcess server({"--scene", "dam_break", "--port", "0", "--pace", "max", "--duration", "0.5",
                        "--stats-interval", "0.2", "--stats-json", stats_path});
  const auto code = server.wait_exit(120s);
  ASSERT_TRUE(code.has_value()) << server.output();
  EXPECT_EQ(*code, 0) << server.output();
  EXPECT_NE(server.output().find("dfsph"), std::string::npos) << server.output();
  std::ifstream stats(stats_path);
  std::string line;
  int with_steps = 0;
  double largest_error = 0;
  int shortened = 0;
  while (std::getline(stats, line)) {
    const auto j = nlohmann::json::parse(line);
    ASSERT_EQ(j.at("solver"), "dfsph") << line;
    EXPECT_EQ(j.at("unconverged_solves").get<int>(), 0) << line;
    if (j.at("steps_per_frame").get<double>() > 0) {
      ++with_steps;
      EXPECT_GE(j.at("density_iterations_per_step").get<double>(), 2.0) << line;
      EXPECT_GE(j.at("divergence_iterations_per_step").get<double>(), 1.0) << line;
      EXPECT_EQ(j.at("viscosity_iterations_per_step").get<double>(), 0.0) << line;  // no viscosity
      // An interval of only the first frame can end with no particle compressed (the column has
      // barely started to fall): the error is reported, and nonzero somewhere in the run.
      EXPECT_GE(j.at("density_error_percent").get<double>(), 0.0) << line;
      largest_error = std::max(largest_error, j.at("density_error_percent").get<double>());
      shortened += j.at("error_limited_steps").get<int>();
    }
  }
  EXPECT_GE(with_steps, 1);
  EXPECT_GT(largest_error, 0.0) << "no interval measured any compression";
  EXPECT_GT(shortened, 0) << "the dam break's step controller shortened no step in 0.5 s";
}

// The slime scene's implicit viscosity shows in the stats line and the JSON.
TEST(ServerProcess, StatsReportTheImplicitViscositySolve) {
  const std::string stats_path = std::string(FLUIDCAST_BINARY_DIR) + "/test_server_process_slime_stats.jsonl";
  std::remove(stats_path.c_str());
  ServerProcess server({"--scene", "slime_bunny", "--port", "0", "--pace", "max", "--duration", "0.1",
                        "--stats-interval", "0.05", "--stats-json", stats_path});
  const auto code = server.wait_exit(120s);
  ASSERT_TRUE(code.has_value()) << server.output();
  EXPECT_EQ(*code, 0) << server.output();
  EXPECT_NE(server.output().find(" viscosity iterations/step"), std::string::npos) << server.output();
  std::ifstream stats(stats_path);
  std::string line;
  int with_steps = 0;
  while (std::getline(stats, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.at("steps_per_frame").get<double>() == 0) continue;
    ++with_steps;
    EXPECT_GE(j.at("viscosity_iterations_per_step").get<double>(), 1.0) << line;
    EXPECT_EQ(j.at("unconverged_solves").get<int>(), 0) << line;
  }
  EXPECT_GE(with_steps, 1);
}

// A scene file whose falling column passes its 5 cm/s speed limit in the first frame.
std::string write_speed_limited_scene() {
  const std::string path = std::string(FLUIDCAST_BINARY_DIR) + "/test_server_process_speed_limited.json";
  std::ofstream out(path);
  out << R"({ "name": "speed_limited", "domain": { "min": [0, 0, 0], "max": [0.4, 0.4, 0.1] },
    "particle_spacing": 0.02, "fluid": { "blocks": [ { "min": [0, 0, 0], "max": [0.1, 0.2, 0.1] } ] },
    "solver": "wcsph", "time_stepping": { "speed_limit": 0.05 } })";
  return path;
}

TEST(ServerProcess, RepairsAreCountedAndWarnedOnce) {
  const std::string stats_path = std::string(FLUIDCAST_BINARY_DIR) + "/test_server_process_repairs.jsonl";
  std::remove(stats_path.c_str());
  ServerProcess server({"--scene", write_speed_limited_scene(), "--port", "0", "--pace", "max", "--duration", "0.3",
                        "--stats-interval", "0.1", "--stats-json", stats_path});
  const auto code = server.wait_exit(120s);
  ASSERT_TRUE(code.has_value()) << server.output();
  EXPECT_EQ(*code, 0) << server.output();
  const std::string out = server.output();
  // The warning comes once, however many intervals have repairs.
  const std::string warning = "particle speeds to the scene's speed limit";
  int warnings = 0;
  for (auto at = out.find(warning); at != std::string::npos; at = out.find(warning, at + 1)) ++warnings;
  EXPECT_EQ(warnings, 1) << out;
  EXPECT_NE(out.find("repairs: speed-limited "), std::string::npos) << out;
  std::ifstream stats(stats_path);
  std::string line;
  std::uint64_t last_total = 0;
  while (std::getline(stats, line)) last_total = nlohmann::json::parse(line).at("speed_limited_total").get<std::uint64_t>();
  EXPECT_GT(last_total, 0u);
}

TEST(ServerProcess, AClientCountsTheFramesTheServerMarkedAsRepaired) {
  ServerProcess server({"--scene", write_speed_limited_scene(), "--port", "0"});
  const auto port = server.wait_for_port(10s);
  ASSERT_TRUE(port.has_value()) << server.output();
  client::StreamClient client(one_shot_client(*port));
  std::mutex mutex;
  std::vector<std::pair<double, bool>> seen;  // sim time, marked
  client.set_frame_tap([&](const client::ReceivedFrame& f, const SceneInfoData&) {
    const auto* frame = f.frame();
    const std::lock_guard lock(mutex);
    seen.emplace_back(frame->sim_time(), frame->repairs() != nullptr && any_repairs(*frame->repairs()));
  });
  client.start();
  ASSERT_TRUE(client.wait_for_state(ClientState::streaming, 5s)) << client.last_disconnect_reason();
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (client.stats().frames_received < 5 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  client.stop();  // every frame counted is in `seen` now, and no more come
  const auto stats = client.stats();
  ASSERT_GE(stats.frames_received, 5u);
  // The column falls faster than its 5 cm/s limit from the first step on: every stepped frame is
  // marked. The initial state (t = 0, sent before the first step) was not stepped, so not repaired.
  const std::lock_guard lock(mutex);
  EXPECT_EQ(seen.size(), stats.frames_received);
  std::uint64_t stepped = 0;
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (seen[i].first == 0) {
      EXPECT_EQ(i, 0u) << "the initial state comes first";
      EXPECT_FALSE(seen[i].second) << "the initial state is marked as repaired";
    } else {
      EXPECT_TRUE(seen[i].second) << "frame at t = " << seen[i].first << " is not marked";
      ++stepped;
    }
  }
  EXPECT_EQ(stats.frames_with_repairs, stepped);
  server.signal(SIGTERM);
  EXPECT_TRUE(server.wait_exit(5s).has_value());
}

TEST(ServerProcess, StrictStopsAtTheFirstRepairWithAnErrorNamingTheFrame) {
  ServerProcess server({"--scene", write_speed_limited_scene(), "--port", "0", "--pace", "max", "--strict"});
  const auto code = server.wait_exit(60s);
  ASSERT_TRUE(code.has_value()) << server.output();
  EXPECT_EQ(*code, 1) << server.output();
  (void)server.wait_for_output("frame 1", 1s);
  EXPECT_NE(server.output().find("--strict: frame 1 "), std::string::npos) << server.output();
  EXPECT_NE(server.output().find("speeds cut to the speed limit"), std::string::npos) << server.output();
}

// Off loopback the server needs TLS (or the token crosses the network in clear text) and a
// token or client certificates; the refusal names what is missing and the three ways forward.
TEST(ServerProcess, NonLoopbackBindWithoutTlsOrWithoutTokenIsRefused) {
  const std::string certs = test_certificates();
  ASSERT_FALSE(certs.empty());
  const std::string token = certs + "/token";
  {
    std::ofstream(token) << "a-token-for-the-test\n";
  }
  const std::vector<std::string> tls{"--tls-cert", certs + "/server.pem", "--tls-key", certs + "/server.key"};
  const auto with = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  const std::vector<std::string> bind{"--bind", "0.0.0.0", "--port", "0", "--scene", "synthetic:100"};
  const std::vector<std::pair<std::vector<std::string>, std::string>> refused{
      {bind, "neither TLS nor a token"},
      {with(bind, {"--token-file", token}), "no TLS (the token would cross the network in clear text)"},
      {with(bind, tls), "no token"},
  };
  for (const auto& [args, missing] : refused) {
    ServerProcess server(args);
    const auto code = server.wait_exit(5s);
    ASSERT_TRUE(code.has_value()) << missing;
    EXPECT_NE(*code, 0);
    (void)server.wait_for_output("--insecure", 1s);
    for (const std::string& part : std::vector<std::string>{missing, "--tls-cert FILE --tls-key FILE", "--token-file FILE", "ssh -L", "--insecure",
                                   "scripts/make-test-cert"})
      EXPECT_NE(server.output().find(part), std::string::npos) << part << " in:\n" << server.output();
  }
  // TLS and a token, client certificates instead of a token, or the risk stated: it serves.
  for (const auto& args : {with(with(bind, tls), {"--token-file", token}),
                           with(with(bind, tls), {"--tls-client-ca", certs + "/ca.pem"}), with(bind, {"--insecure"})}) {
    ServerProcess server(args);
    EXPECT_TRUE(server.wait_for_output("listening on 0.0.0.0:", 10s).has_value()) << server.output();
    server.signal(SIGTERM);
    EXPECT_EQ(server.wait_exit(5s), std::optional<int>(0)) << server.output();
  }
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
