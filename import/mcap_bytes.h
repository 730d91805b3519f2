#pragma once

// Little-endian fields of MCAP records (spec "Serialization"), read with bounds
// checks. Internal to the MCAP reader and summary.

#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>

namespace flue::import::mcap {

inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kDataEnd = 0x0F,
};

// A record field runs past the end of its record.
struct Malformed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Cursor {
 public:
  explicit Cursor(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return bytes_.size() - pos_; }
  std::span<const std::uint8_t> Take(std::size_t n, const char* what) {
    if (n > left())
      throw Malformed(std::string(what) + " needs " + std::to_string(n) + " bytes, " +
                      std::to_string(left()) + " left in the record");
    auto out = bytes_.subspan(pos_, n);
    pos_ += n;
    return out;
  }
  template <typename T>
  T Get(const char* what) {
    T v;
    std::memcpy(&v, Take(sizeof(T), what).data(), sizeof(T));  // little-endian hosts
    return v;
  }
  std::uint8_t U8(const char* w) { return Get<std::uint8_t>(w); }
  std::uint16_t U16(const char* w) { return Get<std::uint16_t>(w); }
  std::uint32_t U32(const char* w) { return Get<std::uint32_t>(w); }
  std::uint64_t U64(const char* w) { return Get<std::uint64_t>(w); }
  std::string String(const char* what) {
    auto s = Take(U32(what), what);
    return std::string(s.begin(), s.end());
  }
  std::span<const std::uint8_t> Rest() { return Take(left(), "rest"); }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
};

static_assert(std::endian::native == std::endian::little, "MCAP fields are read by memcpy");

}  // namespace flue::import::mcap
