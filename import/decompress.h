#pragma once

// Chunk decompression for MCAP's well-known compressions ("", "zstd", "lz4";
// the lz4 one is the LZ4 frame format). Streaming, so that a chunk cut off by
// the end of the file still gives every byte before the cut.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace flue::import {

struct Decompressed {
  std::size_t size = 0;  // bytes written to the output
  std::string error;     // empty when the input decoded to `expected_size` bytes
};

// Decodes `input` into `output` (resized to `expected_size`). Never throws for
// bad data: a truncated or corrupt input returns what decoded before the fault
// and says what went wrong; an unknown compression decodes nothing.
Decompressed Decompress(const std::string& compression, std::span<const std::uint8_t> input,
                        std::size_t expected_size, std::vector<std::uint8_t>& output);

}  // namespace flue::import
