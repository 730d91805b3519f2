// flue check's PNG header check: IHDR read from the first bytes, IEND looked
// for at the end, nothing decoded.

#include "io/image_header.h"
#include "tests/fuzz/fuzz_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const flue::fuzz::Scratch scratch;
  const std::string path = scratch.Write("frame.png", data, size);
  flue::fuzz::ExpectOnlyFlueErrors([&] {
    const flue::io::ImageHeaderResult r = flue::io::ReadImageHeader(path);
    if (r.header) {
      flue::fuzz::Require(r.header->width > 0 && r.header->height > 0, "a positive image size");
      flue::fuzz::Require(r.header->channels >= 1 && r.header->channels <= 4, "1 to 4 channels");
    } else {
      flue::fuzz::Require(!r.error.empty(), "a header or a reason");
    }
  });
  return 0;
}
