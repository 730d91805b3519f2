#include "io/image_header.h"

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>

namespace flue::io {

namespace {

constexpr std::array<unsigned char, 8> kPngSignature = {0x89, 'P',  'N',  'G',
                                                        '\r', '\n', 0x1a, '\n'};
// Length 0, "IEND", CRC: the last 12 bytes of every complete PNG file.
constexpr std::array<unsigned char, 12> kPngEnd = {0,   0,   0,    0,    'I',  'E',
                                                   'N', 'D', 0xae, 0x42, 0x60, 0x82};

std::uint32_t BigEndian32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

ImageHeaderResult ReadImageHeader(const std::string& path) {
  ImageHeaderResult result;
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) {
    result.error = "missing or unreadable";
    return result;
  }
  // Signature (8) + IHDR length and type (8) + IHDR data (13).
  std::array<unsigned char, 29> head{};
  const std::size_t got = std::fread(head.data(), 1, head.size(), file.get());
  if (got == 0) {
    result.error = "empty file";
    return result;
  }
  if (got < kPngSignature.size() ||
      std::memcmp(head.data(), kPngSignature.data(), kPngSignature.size()) != 0) {
    result.error = "not a PNG file (bad signature)";
    return result;
  }
  if (got < head.size() || std::memcmp(head.data() + 12, "IHDR", 4) != 0) {
    result.error = "corrupt PNG: no IHDR chunk";
    return result;
  }
  std::array<unsigned char, 12> tail{};
  if (std::fseek(file.get(), -static_cast<long>(tail.size()), SEEK_END) != 0 ||
      std::fread(tail.data(), 1, tail.size(), file.get()) != tail.size() ||
      std::memcmp(tail.data(), kPngEnd.data(), kPngEnd.size()) != 0) {
    result.error = "truncated PNG: it does not end with an IEND chunk";
    return result;
  }
  ImageHeader header;
  header.width = static_cast<int>(BigEndian32(head.data() + 16));
  header.height = static_cast<int>(BigEndian32(head.data() + 20));
  header.bit_depth = head[24];
  switch (head[25]) {
    case 0:
      header.channels = 1;
      break;
    case 2:  // RGB
    case 3:  // palette, decoded to RGB
      header.channels = 3;
      break;
    case 4:
      header.channels = 2;
      break;
    case 6:
      header.channels = 4;
      break;
    default:
      result.error = "corrupt PNG: unknown colour type " + std::to_string(head[25]);
      return result;
  }
  if (header.width <= 0 || header.height <= 0) {
    result.error = "corrupt PNG: zero or negative size";
    return result;
  }
  result.header = header;
  return result;
}

}  // namespace flue::io
