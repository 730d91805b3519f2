// defects.json, as flue plan reinspect reads it.

#include "io/defects_file.h"
#include "tests/fuzz/fuzz_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const flue::fuzz::Scratch scratch;
  const std::string path = scratch.Write("defects.json", data, size);
  flue::fuzz::ExpectOnlyFlueErrors([&] {
    const flue::io::DefectsFile file = flue::io::ReadDefectsFile(path);
    for (const auto& d : file.defects)
      flue::fuzz::Require(d.position_m.allFinite(), "finite defect positions");
  });
  return 0;
}
