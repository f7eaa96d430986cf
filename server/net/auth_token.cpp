#include "net/auth_token.hpp"

#include <fstream>
#include <stdexcept>

namespace fluidcast::net {

bool constant_time_equal(std::string_view given, std::string_view expected) {
  // Every byte of `given` is compared (against a cycled `expected`), whatever matches first.
  unsigned difference = given.size() == expected.size() ? 0u : 1u;
  const std::size_t n = expected.size();
  for (std::size_t i = 0; i < given.size(); ++i) {
    const auto a = static_cast<unsigned char>(given[i]);
    const auto b = n == 0 ? static_cast<unsigned char>(0) : static_cast<unsigned char>(expected[i % n]);
    difference |= static_cast<unsigned>(a ^ b);
  }
  return difference == 0 && n == given.size();
}

std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("token file '" + path + "': cannot be opened");
  std::string line;
  std::getline(in, line);
  const auto first = line.find_first_not_of(" \t\r\n");
  const auto last = line.find_last_not_of(" \t\r\n");
  if (first == std::string::npos)
    throw std::runtime_error("token file '" + path + "': its first line holds no token");
  return line.substr(first, last - first + 1);
}

}  // namespace fluidcast::net
