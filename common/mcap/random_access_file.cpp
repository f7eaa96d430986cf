#include "mcap/random_access_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include <fmt/format.h>

#include "mcap/mcap_error.hpp"

namespace fluidcast::mcap {

RandomAccessFile::RandomAccessFile(const std::filesystem::path& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw McapError(fmt::format("{}: cannot open: {}", path.string(), std::strerror(errno)));
  struct stat st{};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw McapError(fmt::format("{}: not a regular file", path.string()));
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
}

RandomAccessFile::~RandomAccessFile() {
  if (fd_ >= 0) ::close(fd_);
}

RandomAccessFile::RandomAccessFile(RandomAccessFile&& other) noexcept
    : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)), size_(other.size_) {}

RandomAccessFile& RandomAccessFile::operator=(RandomAccessFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
    size_ = other.size_;
  }
  return *this;
}

std::vector<std::uint8_t> RandomAccessFile::read(std::uint64_t offset, std::uint64_t n, std::string_view what,
                                                 std::uint64_t max_bytes) const {
  std::vector<std::uint8_t> out;
  read_into(offset, n, what, max_bytes, out);
  return out;
}

void RandomAccessFile::read_into(std::uint64_t offset, std::uint64_t n, std::string_view what, std::uint64_t max_bytes,
                                 std::vector<std::uint8_t>& out) const {
  if (offset > size_ || n > size_ - offset)
    throw McapError(fmt::format("{}: {} at offset {} needs {} bytes but the file ends at {}", path_.string(), what,
                                offset, n, size_),
                    offset);
  if (n > max_bytes)
    throw McapError(fmt::format("{}: {} at offset {} is {} bytes, over the limit of {}", path_.string(), what, offset,
                                n, max_bytes),
                    offset);
  out.resize(static_cast<std::size_t>(n));
  std::uint64_t done = 0;
  while (done < n) {
    const ssize_t got = ::pread(fd_, out.data() + done, static_cast<std::size_t>(n - done),
                                static_cast<off_t>(offset + done));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0)
      throw McapError(fmt::format("{}: read of {} at offset {} failed: {}", path_.string(), what, offset + done,
                                  got < 0 ? std::strerror(errno) : "unexpected end of file"),
                      offset + done);
    done += static_cast<std::uint64_t>(got);
  }
}

}  // namespace fluidcast::mcap
