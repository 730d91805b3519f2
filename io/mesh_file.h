#pragma once

// Mesh files by format, so that a command or a job takes whatever mesh a user
// has without knowing its format: PLY (binary or ASCII, flue's own and
// MeshLab's, COLMAP's, CloudCompare's) and Wavefront OBJ (+ MTL texture).

#include <memory>
#include <string>

#include "io/mesh.h"

namespace flue::io {

enum class MeshFormat { kPly, kObj };

// A PLY by its "ply" magic line, whatever its name; else an OBJ by its
// extension (.obj, any case). flue::InputError naming the file when it is
// missing or neither.
MeshFormat MeshFileFormat(const std::string& path);

// The whole mesh in memory, any format above.
Mesh ReadMeshFile(const std::string& path);

// A mesh to stream: a PLY is read from disk in passes (meshes larger than
// memory), an OBJ is read whole first. Throws as ReadMeshFile.
std::unique_ptr<MeshBlocks> OpenMeshFile(const std::string& path);

}  // namespace flue::io
