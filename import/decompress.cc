#include "import/decompress.h"

#include <algorithm>
#include <cstring>
#include <memory>

#include <lz4frame.h>
#include <zstd.h>

namespace flue::import {

namespace {

Decompressed Zstd(std::span<const std::uint8_t> input, std::vector<std::uint8_t>& output) {
  std::unique_ptr<ZSTD_DStream, decltype(&ZSTD_freeDStream)> stream(ZSTD_createDStream(),
                                                                    ZSTD_freeDStream);
  ZSTD_inBuffer in{input.data(), input.size(), 0};
  ZSTD_outBuffer out{output.data(), output.size(), 0};
  std::size_t hint = 1;
  while (in.pos < in.size && out.pos < out.size) {
    hint = ZSTD_decompressStream(stream.get(), &out, &in);
    if (ZSTD_isError(hint)) return {out.pos, std::string("zstd: ") + ZSTD_getErrorName(hint)};
    if (hint == 0) break;  // frame complete
  }
  if (out.pos < out.size) return {out.pos, "zstd data ends early"};
  return {out.pos, ""};
}

Decompressed Lz4(std::span<const std::uint8_t> input, std::vector<std::uint8_t>& output) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION)))
    return {0, "lz4: cannot create a decompression context"};
  std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> context(
      raw, LZ4F_freeDecompressionContext);
  std::size_t in_pos = 0, out_pos = 0;
  while (in_pos < input.size() && out_pos < output.size()) {
    std::size_t in_size = input.size() - in_pos, out_size = output.size() - out_pos;
    const std::size_t hint = LZ4F_decompress(context.get(), output.data() + out_pos, &out_size,
                                             input.data() + in_pos, &in_size, nullptr);
    if (LZ4F_isError(hint)) return {out_pos, std::string("lz4: ") + LZ4F_getErrorName(hint)};
    in_pos += in_size;
    out_pos += out_size;
    if (hint == 0) break;  // frame complete
    if (in_size == 0 && out_size == 0) break;
  }
  if (out_pos < output.size()) return {out_pos, "lz4 data ends early"};
  return {out_pos, ""};
}

}  // namespace

Decompressed Decompress(const std::string& compression, std::span<const std::uint8_t> input,
                        std::size_t expected_size, std::vector<std::uint8_t>& output) {
  output.resize(expected_size);
  if (compression.empty()) {
    const std::size_t n = std::min(input.size(), expected_size);
    if (n > 0) std::memcpy(output.data(), input.data(), n);
    if (input.size() < expected_size) return {n, "data ends early"};
    return {n, ""};
  }
  if (compression == "zstd") return Zstd(input, output);
  if (compression == "lz4") return Lz4(input, output);
  return {0, "unknown compression '" + compression + "' (flue reads none, zstd and lz4)"};
}

}  // namespace flue::import
