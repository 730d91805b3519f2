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
#include <string>
#include <vector>

#include <Eigen/Core>

namespace flue::io {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> colors;  // empty or one per vertex
  std::vector<Eigen::Vector3f> normals;                   // empty or one per vertex
  std::vector<Eigen::Vector3i> faces;                     // counter-clockwise seen from outside

  // Empty when consistent, else what is wrong (colour count, index out of range).
  std::string Check() const;
};

// flue::IoError when writing fails, flue::InputError when the mesh is inconsistent.
void WritePly(const std::string& path, const Mesh& mesh);
// flue::InputError naming the file and what is wrong for a malformed PLY.
Mesh ReadPly(const std::string& path);

// The element counts a PLY header declares, without reading the data (a
// stage's output check on a 400 MB point cloud). Same errors as ReadPly for
// the header.
struct PlyCounts {
  std::size_t vertices = 0, faces = 0;
};
PlyCounts ReadPlyCounts(const std::string& path);

}  // namespace flue::io
