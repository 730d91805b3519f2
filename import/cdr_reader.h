#pragma once

// A decoder for XCDR1 (plain CDR, DDS-XTypes 1.3 section 7.4.1, as ROS 2's rmw
// layers write it), hand-written for the few fixed message types flue imports.
// The payload starts with a 4-byte encapsulation header (0x00 0x00 big endian,
// 0x00 0x01 little endian, then 2 option bytes); primitives are aligned to
// their size (8-byte types to 8) relative to the byte after that header.
// Strings are a uint32 length that counts a terminating NUL, then the bytes;
// sequences a uint32 element count, then the elements.

#include <cstdint>
#include <span>
#include <string>

namespace flue::import {

class CdrReader {
 public:
  // Throws flue::InputError for a payload shorter than the header or an
  // encapsulation other than CDR_BE / CDR_LE (XCDR2, parameter lists).
  explicit CdrReader(std::span<const std::uint8_t> payload);

  bool little_endian() const { return little_; }
  std::size_t offset() const { return pos_; }  // from the byte after the header
  std::size_t remaining() const { return body_.size() - pos_; }

  std::uint8_t U8();
  std::uint32_t U32();
  std::int32_t I32() { return static_cast<std::int32_t>(U32()); }
  double F64();
  void F64s(double* out, std::size_t n);
  std::string String();
  // A sequence<uint8>: its bytes, in place.
  std::span<const std::uint8_t> ByteSequence();

 private:
  void Align(std::size_t n);
  const std::uint8_t* Take(std::size_t n, const char* what);

  std::span<const std::uint8_t> body_;
  std::size_t pos_ = 0;
  bool little_ = true;
};

}  // namespace flue::import
