// The Wavefront OBJ reader (tinyobjloader behind flue's checks), with the
// material file it names: input cut at the first NUL into mesh.obj and mesh.mtl.

#include "tests/fuzz/mesh_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const flue::fuzz::Scratch scratch;
  const std::vector<std::string> parts = flue::fuzz::Split(data, size, 2);
  if (parts.size() > 1) {
    scratch.Write("mesh.mtl", parts[1]);
  } else {
    scratch.Remove("mesh.mtl");
  }
  flue::fuzz::CheckMeshFile(scratch.Write("mesh.obj", parts[0]));
  return 0;
}
