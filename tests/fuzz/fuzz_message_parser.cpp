// libFuzzer target: any byte sequence, split at any point, must leave the parser in a defined
// state (good / need_more / bad) without reading out of bounds. Built with the `fuzz` preset.
#include <cstddef>
#include <cstdint>
#include <span>

#include "protocol/message_parser.hpp"
#include "protocol/messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // The first byte picks where to split the input between two feed() calls.
  const std::size_t split = data[0] % size;
  const std::span<const std::uint8_t> rest(data + 1, size - 1);
  fluidcast::MessageParser parser(fluidcast::ParserLimits{1 << 16, 16, 256});
  const std::size_t cut = split < rest.size() ? split : rest.size();
  parser.feed(rest.first(cut));
  for (int round = 0; round < 2; ++round) {
    for (;;) {
      const auto n = parser.next();
      if (n.status != fluidcast::ParseStatus::good) break;
      // Touch what a session would read.
      const auto* m = n.message;
      if (const auto* h = m->payload_as_Hello(); h && h->client_name()) (void)h->client_name()->size();
      if (const auto* f = m->payload_as_Frame()) {
        std::vector<fluidcast::wire::Particle> out;
        fluidcast::decode_particles(*f, out);
      }
      (void)fluidcast::payload_name(m->payload_type());
    }
    parser.feed(rest.subspan(cut));
  }
  return 0;
}
