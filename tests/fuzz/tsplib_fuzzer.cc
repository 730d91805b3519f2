// The TSPLIB 95 reader of flue plan tsp.

#include "planning/tsplib.h"
#include "tests/fuzz/fuzz_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const flue::fuzz::Scratch scratch;
  const std::string path = scratch.Write("problem.tsp", data, size);
  flue::fuzz::ExpectOnlyFlueErrors([&] {
    const flue::plan::TsplibProblem p = flue::plan::ReadTsplib(path);
    flue::fuzz::Require(p.distances.rows() == p.distances.cols(), "a square distance matrix");
  });
  return 0;
}
