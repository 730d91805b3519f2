// The MAVLink 2 frame parser: arbitrary bytes fed in arbitrary pieces, with and
// without a signing key. Every frame it delivers is a known message at full
// payload length, and encodes and parses back to itself.

#include "io/mavlink.h"
#include "tests/fuzz/fuzz_files.h"

namespace mavlink = flue::io::mavlink;

namespace {

void CheckRoundTrip(const mavlink::Frame& f, const mavlink::SigningKey& key) {
  flue::fuzz::Require(mavlink::CrcExtra(f.message_id).has_value(), "a known message id");
  mavlink::Frame again = f;
  const std::vector<std::uint8_t> bytes =
      f.is_signed ? mavlink::EncodeSigned(f, {key, f.link_id}, f.timestamp) : mavlink::Encode(f);
  mavlink::Parser parser;
  parser.Feed(bytes.data(), bytes.size());
  const std::optional<mavlink::Frame> back = parser.Next();
  flue::fuzz::Require(back.has_value() && !parser.Next(), "one frame back");
  flue::fuzz::Require(back->message_id == f.message_id && back->system_id == f.system_id &&
                          back->component_id == f.component_id && back->sequence == f.sequence &&
                          back->payload == f.payload && back->is_signed == f.is_signed &&
                          back->link_id == f.link_id && back->timestamp == f.timestamp,
                      "the frame parses back to itself");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  // First byte: bit 0 signing on, the rest the piece length for Feed.
  const bool with_key = data[0] & 1;
  const std::size_t piece = 1 + (data[0] >> 1);
  mavlink::SigningKey key{};
  key[0] = data[1];
  data += 2;
  size -= 2;
  flue::fuzz::ExpectOnlyFlueErrors([&] {
    mavlink::Parser parser;
    if (with_key) parser.SetSigningKey(key, 1000);
    for (std::size_t at = 0; at < size; at += piece) {
      parser.Feed(data + at, std::min(piece, size - at));
      while (const std::optional<mavlink::Frame> f = parser.Next()) {
        flue::fuzz::Require(with_key == (f->signature != mavlink::SignatureCheck::kUnchecked),
                            "signatures checked exactly when a key is set");
        CheckRoundTrip(*f, key);
        // The unpackers read any payload of a known message.
        (void)mavlink::UnpackMissionItemInt(f->payload);
        (void)mavlink::UnpackMissionRequest(f->payload);
        (void)mavlink::UnpackMissionAck(f->payload);
        (void)mavlink::UnpackMissionCount(f->payload);
      }
    }
  });
  return 0;
}
