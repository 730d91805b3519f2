#pragma once

// Image facts read from a file's first bytes, without decoding: what `flue check`
// needs to validate 20,000 frames in seconds. PNG is read from its IHDR chunk and
// its end is checked for the IEND chunk, which catches truncated files; other
// formats are reported as unsupported.

#include <optional>
#include <string>

namespace flue::io {

struct ImageHeader {
  int width = 0;
  int height = 0;
  int channels = 0;   // 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA; palette images count 3
  int bit_depth = 0;  // bits per channel
};

struct ImageHeaderResult {
  std::optional<ImageHeader> header;
  std::string error;  // why header is empty: "missing", "not a PNG file", "truncated ..."
};

ImageHeaderResult ReadImageHeader(const std::string& path);

}  // namespace flue::io
