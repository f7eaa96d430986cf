// Token comparison and token files.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "app/token_file.hpp"
#include "net/auth_token.hpp"

namespace fluidcast::net {
namespace {

TEST(AuthToken, EqualOnlyForTheSameBytes) {
  EXPECT_TRUE(constant_time_equal("s3cret", "s3cret"));
  EXPECT_FALSE(constant_time_equal("s3creT", "s3cret"));
  EXPECT_FALSE(constant_time_equal("s3cre", "s3cret"));
  EXPECT_FALSE(constant_time_equal("s3crets3cret", "s3cret"));  // a repeat is not a match
  EXPECT_FALSE(constant_time_equal("", "s3cret"));
  EXPECT_FALSE(constant_time_equal("x", ""));
  EXPECT_TRUE(constant_time_equal("", ""));
}

TEST(AuthToken, ReadsTheFirstLineTrimmed) {
  const std::string path = std::string(FLUIDCAST_BINARY_DIR) + "/test_auth_token.txt";
  {
    std::ofstream out(path);
    out << "  tok-123 \nsecond line\n";
  }
  EXPECT_EQ(app::read_token_file(path), "tok-123");
  {
    std::ofstream out(path);
    out << "\n";
  }
  EXPECT_THROW((void)app::read_token_file(path), std::runtime_error);
  std::remove(path.c_str());
  try {
    (void)app::read_token_file(path);
    FAIL() << "a missing file must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fluidcast::net
