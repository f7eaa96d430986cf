#include "net/auth_token.hpp"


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

}  // namespace fluidcast::net
