#pragma once

// MAVLink 2 message signing (mavlink.io, "Message Signing"): a signed frame has
// incompat flag 0x01 and 13 bytes after its CRC: link id (1), timestamp (6,
// little-endian, units of 10 us since 2015-01-01 00:00 UTC) and the signature
// (6), the first 48 bits of SHA-256(secret key + header + payload + CRC + link
// id + timestamp). A receiver drops frames whose signature does not match and
// frames whose timestamp does not increase on their (system, component, link)
// stream (replays).

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

namespace flue::io::mavlink {

constexpr std::uint8_t kIncompatSigned = 0x01;
constexpr std::size_t kSignatureSize = 13;  // link id, timestamp, signature

using SigningKey = std::array<std::uint8_t, 32>;

// What the sender adds to every frame it signs.
struct Signing {
  SigningKey key{};
  std::uint8_t link_id = 0;
};

// The signature timestamp of `time`: 10 us units since 2015-01-01 00:00:00 UTC.
std::uint64_t SigningTimestamp(std::chrono::system_clock::time_point time);

// The 6-byte signature of a frame: `frame` holds header, payload, CRC, link id
// and timestamp (everything of a signed frame except the signature itself).
std::array<std::uint8_t, 6> Signature48(const SigningKey& key, const std::uint8_t* frame,
                                        std::size_t size);

// SHA-256 of `size` bytes (OpenSSL).
std::array<std::uint8_t, 32> Sha256(const std::uint8_t* data, std::size_t size);

// Reads a signing key file. Three forms, told apart by their content:
//   64 hexadecimal digits (whitespace around them ignored): the 32-byte key;
//   exactly 32 bytes that are not such digits: the raw key;
//   anything else: a passphrase (one line, its line break dropped), whose
//   SHA-256 is the key, as Mission Planner, MAVProxy and node-mavlink derive it.
// Throws flue::InputError naming the file when it cannot be read or is empty.
SigningKey ReadSigningKey(const std::string& file);

}  // namespace flue::io::mavlink
