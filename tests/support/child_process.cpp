#include "child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

extern char** environ;

namespace fluidcast::testing {

ChildProcess::ChildProcess(const std::string& executable, std::vector<std::string> args,
                           std::vector<std::string> extra_env) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe() failed");
  // The inherited environment, with `extra_env` entries replacing variables of the same name.
  const auto name_of = [](const std::string& entry) { return entry.substr(0, entry.find('=')); };
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    bool replaced = false;
    for (const auto& extra : extra_env) replaced = replaced || name_of(extra) == name_of(entry);
    if (!replaced) env.push_back(entry);
  }
  for (auto& e : extra_env) env.push_back(std::move(e));
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error("fork() failed");
  if (pid_ == 0) {
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::close(fds[0]);
    ::close(fds[1]);
    std::vector<char*> argv{const_cast<char*>(executable.c_str())};
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<char*> envp;
    for (auto& e : env) envp.push_back(e.data());
    envp.push_back(nullptr);
    ::execve(executable.c_str(), argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  out_ = fds[0];
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !exited_) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  if (out_ >= 0) ::close(out_);
}

void ChildProcess::drain(int timeout_ms) {
  pollfd p{out_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) > 0) {
    char buffer[8192];
    const auto n = ::read(out_, buffer, sizeof buffer);
    if (n > 0) output_.append(buffer, static_cast<std::size_t>(n));
  }
}

std::optional<std::string> ChildProcess::wait_for_output(const std::string& marker,
                                                         std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (const auto at = output_.find(marker); at != std::string::npos) {
      const auto begin = at + marker.size();
      if (const auto end = output_.find('\n', begin); end != std::string::npos)
        return output_.substr(begin, end - begin);
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    drain(50);
  }
}

void ChildProcess::signal(int sig) {
  if (pid_ > 0 && !exited_) ::kill(pid_, sig);
}

std::optional<int> ChildProcess::wait_exit(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!exited_) {
    const pid_t r = ::waitpid(pid_, &status_, WNOHANG);
    if (r == pid_) {
      exited_ = true;
      break;
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    drain(20);
  }
  for (int i = 0; i < 50; ++i) drain(0);
  if (WIFEXITED(status_)) return WEXITSTATUS(status_);
  if (WIFSIGNALED(status_)) return -WTERMSIG(status_);
  return -1000;
}

RunResult run_program(const std::string& executable, std::vector<std::string> args,
                      std::chrono::milliseconds timeout, std::vector<std::string> extra_env) {
  ChildProcess child(executable, std::move(args), std::move(extra_env));
  RunResult result;
  const auto code = child.wait_exit(timeout);
  result.exit_code = code ? *code : -1000;
  result.output = child.output();
  return result;
}

std::string scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test-scratch" /
                   (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace fluidcast::testing
