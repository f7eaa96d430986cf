#include "raw_peer.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>

namespace fluidcast::testing {

using Clock = std::chrono::steady_clock;

RawPeer::RawPeer(std::uint16_t port, int receive_buffer) {
  fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd_ < 0) throw std::runtime_error("socket() failed");
  if (receive_buffer > 0)
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0)
    throw std::runtime_error("connect() to the test server failed");
}

RawPeer::~RawPeer() {
  if (fd_ >= 0) ::close(fd_);
}

bool RawPeer::send(std::span<const std::uint8_t> bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const auto n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

std::uint16_t RawPeer::local_port() const {
  sockaddr_in address{};
  socklen_t length = sizeof address;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &length);
  return ntohs(address.sin_port);
}

void RawPeer::shutdown_send() { ::shutdown(fd_, SHUT_WR); }

long RawPeer::read_some(std::chrono::milliseconds timeout) {
  if (closed_) return -1;
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (ready == 0) return 0;
  const auto n = ::recv(fd_, chunk_.data(), chunk_.size(), 0);
  if (n <= 0) {
    closed_ = true;
    return -1;
  }
  parser_.feed(std::span<const std::uint8_t>(chunk_.data(), static_cast<std::size_t>(n)));
  return static_cast<long>(n);
}

std::optional<std::vector<std::uint8_t>> RawPeer::read_message(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const auto next = parser_.next();
    if (next.status == ParseStatus::good) return std::vector<std::uint8_t>(next.bytes.begin(), next.bytes.end());
    if (next.status == ParseStatus::bad) return std::nullopt;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return std::nullopt;
    if (read_some(left) < 0) return std::nullopt;
  }
}

std::optional<std::pair<wire::ErrorCode, std::string>> RawPeer::read_error(
    std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    const auto message = read_message(left);
    if (!message) return std::nullopt;
    const auto* root = message_root(*message);
    if (const auto* error = root->payload_as_Error())
      return std::pair{error->code(), error->message() ? error->message()->str() : std::string{}};
  }
  return std::nullopt;
}

bool RawPeer::wait_closed(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!closed_) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    read_some(left);
    // Discard what arrived; only the end of the stream matters here.
    while (parser_.next().status == ParseStatus::good) {
    }
  }
  return true;
}

}  // namespace fluidcast::testing
