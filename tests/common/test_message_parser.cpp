// The framing parser: incremental feeding, limits checked before allocation, hostile bytes.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <vector>

#include "protocol/message_parser.hpp"
#include "protocol/messages.hpp"

// GCC sees the replaced operator new/delete pair below as a mismatch; it is not one.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Largest single allocation made through operator new while `g_track` is set: lets a test prove
// that a huge length prefix is rejected before anything of that size is allocated.
namespace {
std::atomic<bool> g_track{false};
std::atomic<std::size_t> g_largest{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_track.load(std::memory_order_relaxed)) {
    std::size_t prev = g_largest.load();
    while (size > prev && !g_largest.compare_exchange_weak(prev, size)) {
    }
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace fluidcast {
namespace {

std::vector<std::uint8_t> bytes_of(const SharedBuffer& b) {
  return {b->bytes().begin(), b->bytes().end()};
}

std::vector<std::uint8_t> le32(std::uint32_t v) {
  return {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
          static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)};
}

ParserLimits big_limits() { return ParserLimits{1u << 20, 16, 1024}; }

std::vector<SharedBuffer> sample_messages() {
  std::vector<wire::Particle> ps(100, wire::Particle(0.5f, 0.5f, 0.5f, 0.01f));
  return {encode_hello(HelloData{kProtocolVersion, "a", true, 0, "t"}),
          encode_frame(FrameHeader{1, 0.1, 5}, ps),
          encode_control(wire::ControlAction::Step, 0, 3),
          encode_error(wire::ErrorCode::BadMessage, "x"),
          encode_frame(FrameHeader{2, 0.2, 6}, ps),
          encode_bye("done")};
}

TEST(MessageParser, OneByteAtATime) {
  const auto messages = sample_messages();
  std::vector<std::uint8_t> stream;
  for (const auto& m : messages) stream.insert(stream.end(), m->bytes().begin(), m->bytes().end());

  MessageParser parser(big_limits());
  std::vector<wire::Payload> got;
  for (const std::uint8_t byte : stream) {
    parser.feed(std::span(&byte, 1));
    for (;;) {
      const auto n = parser.next();
      ASSERT_NE(n.status, ParseStatus::bad) << n.error;
      if (n.status == ParseStatus::need_more) break;
      got.push_back(n.message->payload_type());
    }
  }
  const std::vector<wire::Payload> expected{wire::Payload::Hello, wire::Payload::Frame,
                                            wire::Payload::Control, wire::Payload::Error,
                                            wire::Payload::Frame, wire::Payload::Bye};
  EXPECT_EQ(got, expected);
  EXPECT_EQ(parser.buffered(), 0u);
}

TEST(MessageParser, ManyMessagesInOneBufferKeepTheirBytes) {
  const auto messages = sample_messages();
  std::vector<std::uint8_t> stream;
  for (int round = 0; round < 3; ++round)
    for (const auto& m : messages) stream.insert(stream.end(), m->bytes().begin(), m->bytes().end());
  MessageParser parser(big_limits());
  parser.feed(stream);
  std::size_t i = 0;
  for (auto n = parser.next(); n.status == ParseStatus::good; n = parser.next(), ++i) {
    const auto& expected = messages[i % messages.size()]->bytes();
    ASSERT_EQ(n.bytes.size(), expected.size());
    EXPECT_EQ(std::memcmp(n.bytes.data(), expected.data(), expected.size()), 0);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(n.bytes.data()) % 16, 0u) << "message " << i;
  }
  EXPECT_EQ(i, 3 * messages.size());
}

TEST(MessageParser, SplitAcrossFeedsAtEveryPosition) {
  const auto frame = bytes_of(sample_messages()[1]);
  for (std::size_t cut = 0; cut <= frame.size(); cut += 7) {
    MessageParser parser(big_limits());
    parser.feed(std::span(frame).first(cut));
    if (cut < frame.size()) {
      EXPECT_EQ(parser.next().status, ParseStatus::need_more) << cut;
    }
    parser.feed(std::span(frame).subspan(cut));
    const auto n = parser.next();
    ASSERT_EQ(n.status, ParseStatus::good) << "cut at " << cut << ": " << n.error;
    EXPECT_EQ(n.message->payload_type(), wire::Payload::Frame);
  }
}

TEST(MessageParser, HugeLengthIsRejectedBeforeAllocating) {
  MessageParser parser(ParserLimits{4096, 16, 64});
  auto header = le32(0xFFFFFFFFu);  // "4 GiB follow"
  g_largest = 0;
  g_track = true;
  parser.feed(header);
  const auto n = parser.next();
  // Feed more garbage: a failed parser must not buffer it.
  std::vector<std::uint8_t> more(1000, 0xAB);
  parser.feed(more);
  g_track = false;
  EXPECT_EQ(n.status, ParseStatus::bad);
  EXPECT_NE(n.error.find("exceeds the limit of 4096"), std::string::npos) << n.error;
  EXPECT_LT(g_largest.load(), 1024u) << "no allocation near the announced size";
  EXPECT_EQ(parser.buffered(), 0u);
  EXPECT_EQ(parser.next().status, ParseStatus::bad) << "bad is final";
}

TEST(MessageParser, LengthJustOverTheLimitIsBad) {
  MessageParser parser(ParserLimits{4096, 16, 64});
  parser.feed(le32(4097));
  EXPECT_EQ(parser.next().status, ParseStatus::bad);
  MessageParser ok(ParserLimits{4096, 16, 64});
  ok.feed(le32(4096));
  EXPECT_EQ(ok.next().status, ParseStatus::need_more);
}

TEST(MessageParser, WrongIdentifierIsNamed) {
  auto bytes = bytes_of(encode_bye("x"));
  std::memcpy(bytes.data() + 8, "NOPE", 4);
  MessageParser parser(big_limits());
  parser.feed(bytes);
  const auto n = parser.next();
  EXPECT_EQ(n.status, ParseStatus::bad);
  EXPECT_NE(n.error.find("'NOPE'"), std::string::npos) << n.error;
}

TEST(MessageParser, TruncatedBufferNeedsMoreAndVerifyMessageAgrees) {
  const auto bytes = bytes_of(encode_hello(HelloData{}));
  const auto r = verify_message(std::span(bytes).first(bytes.size() - 1), big_limits());
  EXPECT_EQ(r.status, ParseStatus::need_more);
  EXPECT_EQ(r.message_bytes, bytes.size());
}

TEST(MessageParser, TooShortForAFlatBuffer) {
  MessageParser parser(big_limits());
  auto bytes = le32(4);
  bytes.insert(bytes.end(), {'F', 'L', 'C', '1'});
  parser.feed(bytes);
  EXPECT_EQ(parser.next().status, ParseStatus::bad);
}

TEST(MessageParser, OffsetsPointingOutsideTheBufferAreBad) {
  // Take a good Hello and corrupt its root offset, then every 4-byte word in turn: the verifier
  // must answer bad (or good, for words that are not offsets), and never read out of bounds
  // (ASan in CI holds the second half of that).
  const auto good = bytes_of(encode_hello(HelloData{kProtocolVersion, "client", true, 0, "tok"}));
  int bad = 0;
  for (std::size_t at = 4; at + 4 <= good.size(); at += 4) {
    if (at == 8) continue;  // the identifier, tested above
    for (std::uint32_t value : {0x7FFFFFF0u, 0xFFFFFFFFu, static_cast<std::uint32_t>(good.size())}) {
      auto bytes = good;
      std::memcpy(bytes.data() + at, &value, 4);
      MessageParser parser(big_limits());
      parser.feed(bytes);
      const auto n = parser.next();
      if (n.status == ParseStatus::bad) ++bad;
      if (n.status == ParseStatus::good) (void)n.message->payload_type();
    }
  }
  auto root = good;
  const std::uint32_t outside = 0x00FFFFFFu;
  std::memcpy(root.data() + 4, &outside, 4);
  MessageParser parser(big_limits());
  parser.feed(root);
  EXPECT_EQ(parser.next().status, ParseStatus::bad) << "root offset beyond the buffer";
  EXPECT_GT(bad, 5);
}

TEST(MessageParser, RandomBytesNeverCrashAndAreRejected) {
  std::mt19937 rng(1234);
  int bad = 0, need_more = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<std::uint8_t> bytes(std::uniform_int_distribution<int>(0, 200)(rng));
    for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
    if (trial % 2 == 0 && bytes.size() >= 12) {
      // Plausible framing: a small length and the right identifier, garbage body.
      const auto len = static_cast<std::uint32_t>(bytes.size() - 4);
      std::memcpy(bytes.data(), &len, 4);
      std::memcpy(bytes.data() + 8, "FLC1", 4);
    }
    MessageParser parser(ParserLimits{4096, 16, 64});
    parser.feed(bytes);
    const auto n = parser.next();
    if (n.status == ParseStatus::bad) ++bad;
    if (n.status == ParseStatus::need_more) ++need_more;
    if (n.status == ParseStatus::good) {
      // Astronomically unlikely; if so it must be safe to read.
      (void)payload_name(n.message->payload_type());
    }
  }
  EXPECT_GT(bad, 1900);
}

TEST(MessageParser, DepthLimitRejectsDeepMessages) {
  // A Welcome holds a nested SceneInfo (depth 3 with the Message and the Welcome).
  const auto bytes = bytes_of(encode_welcome("s", SceneInfoData{}));
  EXPECT_EQ(verify_message(bytes, ParserLimits{1u << 20, 16, 1024}).status, ParseStatus::good);
  EXPECT_EQ(verify_message(bytes, ParserLimits{1u << 20, 1, 1024}).status, ParseStatus::bad);
  EXPECT_EQ(verify_message(bytes, ParserLimits{1u << 20, 16, 1}).status, ParseStatus::bad);
}

}  // namespace
}  // namespace fluidcast
