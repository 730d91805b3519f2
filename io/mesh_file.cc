#include "io/mesh_file.h"

#include <cctype>
#include <filesystem>
#include <fstream>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::io {
namespace {

// Holds the mesh that MeshInMemory streams, so an OBJ read whole can be handed
// out as MeshBlocks.
struct MeshHolder {
  Mesh mesh;
};

class OwnedMeshBlocks : private MeshHolder, public MeshInMemory {
 public:
  OwnedMeshBlocks(Mesh mesh, const std::string& path)
      : MeshHolder{std::move(mesh)}, MeshInMemory(this->mesh, path) {}
};

}  // namespace

MeshFormat MeshFileFormat(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the mesh");
  std::string magic;
  std::getline(in, magic);
  if (Trim(magic) == "ply") return MeshFormat::kPly;  // as the PLY reader takes it
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".obj") return MeshFormat::kObj;
  throw InputError(path +
                   ": not a mesh flue reads (a PLY starts with \"ply\"; an OBJ ends in .obj)");
}

Mesh ReadMeshFile(const std::string& path) {
  return MeshFileFormat(path) == MeshFormat::kPly ? ReadPly(path) : ReadObj(path);
}

std::unique_ptr<MeshBlocks> OpenMeshFile(const std::string& path) {
  if (MeshFileFormat(path) == MeshFormat::kPly) return std::make_unique<PlyMeshBlocks>(path);
  return std::make_unique<OwnedMeshBlocks>(ReadObj(path), path);
}

}  // namespace flue::io
