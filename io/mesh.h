#pragma once

// Triangle meshes with optional per-vertex colour, and binary PLY (the format
// MeshLab, CloudCompare and COLMAP read and write).
//   WritePly: binary_little_endian 1.0, vertex {float x y z [float nx ny nz]
//             [uchar red green blue]}, face {list uchar int vertex_indices}; a point
//             cloud (no faces) has no face element, like COLMAP's fused.ply.
//   ReadPly:  ascii or binary_little_endian; vertex x y z as float or double,
//             optional red green blue (uchar) and nx ny nz (kept); faces as lists of 3;
//             other properties are skipped.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace flue::io {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> colors;  // empty or one per vertex
  std::vector<Eigen::Vector3f> normals;                   // empty or one per vertex
  std::vector<Eigen::Vector3i> faces;                     // counter-clockwise seen from outside
  // A texture: per face corner (3 per face) its texture coordinate as OBJ's vt
  // (0, 0 the image's bottom left, 1, 1 its top right), and the image's path.
  std::vector<Eigen::Vector2f> corner_uv;
  std::string texture;

  // Empty when consistent, else what is wrong (colour count, index out of range).
  std::string Check() const;
};

// flue::IoError when writing fails, flue::InputError when the mesh is inconsistent.
void WritePly(const std::string& path, const Mesh& mesh);

// Drops the vertices with a coordinate that is not finite and every face that
// uses one (the rest renumbered, colours, normals and texture coordinates kept
// with theirs); returns how many vertices went. Other tools write them: COLMAP's
// poisson_mesher (Screened Poisson 8.0) wrote a NaN vertex into the demo's
// dense mesh.
std::size_t DropNonFiniteVertices(Mesh& mesh);
// flue::InputError naming the file and what is wrong for a malformed PLY.
Mesh ReadPly(const std::string& path);

// Wavefront OBJ through tinyobjloader: positions, faces (polygons
// triangulated), per-vertex colour where given, and one texture: the first
// material's map_Kd, relative to the OBJ's folder, with each corner's vt (what
// flue fast's mesh_textured.obj holds). Throws flue::InputError naming the
// file for a malformed OBJ, faces without vt beside faces with, or a texture
// image that does not exist.
Mesh ReadObj(const std::string& path);

// The element counts a PLY header declares, without reading the data (a
// stage's output check on a 400 MB point cloud). Same errors as ReadPly for
// the header.
struct PlyCounts {
  std::size_t vertices = 0, faces = 0;
};
PlyCounts ReadPlyCounts(const std::string& path);

// A mesh handed out block by block, so a job can work on meshes larger than it
// may hold (flue unwrap): every pass calls the block function for consecutive
// vertices (or faces), `first` being the index of the block's first one.
class MeshBlocks {
 public:
  using Rgb = Eigen::Matrix<std::uint8_t, 3, 1>;
  using VertexBlock = std::function<void(std::size_t first, const std::vector<Eigen::Vector3f>&,
                                         const std::vector<Rgb>& colours)>;  // colours may be empty
  // corner_uv: 3 per face of the block, or empty without a texture.
  using FaceBlock = std::function<void(std::size_t first, const std::vector<Eigen::Vector3i>&,
                                       const std::vector<Eigen::Vector2f>& corner_uv)>;
  virtual ~MeshBlocks() = default;
  virtual PlyCounts counts() const = 0;
  virtual bool has_colour() const = 0;
  virtual std::string texture() const { return {}; }  // Mesh::texture, or empty
  // What errors about the mesh name: its file, or "mesh" for one made in memory.
  virtual std::string name() const { return "mesh"; }
  virtual void ForEachVertexBlock(const VertexBlock& block) const = 0;
  virtual void ForEachFaceBlock(const FaceBlock& block) const = 0;
};

// A mesh in memory, in one block.
class MeshInMemory : public MeshBlocks {
 public:
  explicit MeshInMemory(const Mesh& mesh, std::string name = "mesh")
      : mesh_(mesh), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  PlyCounts counts() const override { return {mesh_.vertices.size(), mesh_.faces.size()}; }
  bool has_colour() const override { return !mesh_.colors.empty(); }
  std::string texture() const override { return mesh_.corner_uv.empty() ? "" : mesh_.texture; }
  void ForEachVertexBlock(const VertexBlock& block) const override;
  void ForEachFaceBlock(const FaceBlock& block) const override;

 private:
  const Mesh& mesh_;
  std::string name_;
};

// A PLY file read from disk on every pass, `block_size` elements at a time;
// only one block is held. The constructor reads the header; the passes throw
// flue::InputError naming the file for truncated data or a face that is not a
// triangle (face indices are the caller's to check against counts()).
class PlyMeshBlocks : public MeshBlocks {
 public:
  explicit PlyMeshBlocks(std::string path, std::size_t block_size = 1 << 20);
  ~PlyMeshBlocks() override;
  PlyCounts counts() const override;
  bool has_colour() const override;
  std::string name() const override { return path_; }
  void ForEachVertexBlock(const VertexBlock& block) const override;
  void ForEachFaceBlock(const FaceBlock& block) const override;

 private:
  struct Layout;
  std::string path_;
  std::size_t block_size_;
  std::unique_ptr<Layout> layout_;
};

}  // namespace flue::io
