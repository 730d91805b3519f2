// The PLY reader (ASCII and binary), whole and streamed in passes.

#include "tests/fuzz/mesh_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const flue::fuzz::Scratch scratch;
  flue::fuzz::CheckMeshFile(scratch.Write("mesh.ply", data, size));
  return 0;
}
