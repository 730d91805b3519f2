// Wavefront OBJ through tinyobjloader (io/mesh.h: ReadObj).

#include <filesystem>

#include <tiny_obj_loader.h>

#include "io/error.h"
#include "io/mesh.h"

namespace flue::io {

Mesh ReadObj(const std::string& path) {
  namespace fs = std::filesystem;
  if (!fs::exists(path)) throw InputError(path + ": cannot open for reading (missing)");
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = true;
  config.mtl_search_path = fs::path(path).parent_path().string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, config))
    throw InputError(path + ": not a readable OBJ (" + reader.Error() + ")");
  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  Mesh mesh;
  const std::size_t n = attrib.vertices.size() / 3;
  mesh.vertices.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    mesh.vertices.emplace_back(attrib.vertices[3 * i], attrib.vertices[3 * i + 1],
                               attrib.vertices[3 * i + 2]);
  // tinyobjloader fills colours with 1 where the file has none.
  bool coloured = false;
  for (const float c : attrib.colors) coloured = coloured || c != 1.0f;
  if (coloured && attrib.colors.size() == attrib.vertices.size())
    for (std::size_t i = 0; i < n; ++i)
      mesh.colors.push_back((Eigen::Vector3f(attrib.colors[3 * i], attrib.colors[3 * i + 1],
                                             attrib.colors[3 * i + 2]) *
                             255.0f)
                                .array()
                                .round()
                                .cwiseMax(0)
                                .cwiseMin(255)
                                .cast<std::uint8_t>());
  std::size_t with_uv = 0, corners = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes())
    for (std::size_t f = 0; f * 3 + 2 < shape.mesh.indices.size(); ++f) {
      Eigen::Vector3i face;
      for (int k = 0; k < 3; ++k) {
        const tinyobj::index_t& index = shape.mesh.indices[3 * f + static_cast<std::size_t>(k)];
        face[k] = index.vertex_index;
        ++corners;
        if (index.texcoord_index < 0) continue;
        ++with_uv;
        const auto t = static_cast<std::size_t>(index.texcoord_index);
        mesh.corner_uv.emplace_back(attrib.texcoords[2 * t], attrib.texcoords[2 * t + 1]);
      }
      mesh.faces.push_back(face);
    }
  const std::vector<tinyobj::material_t>& materials = reader.GetMaterials();
  const std::string texture = materials.empty() ? "" : materials[0].diffuse_texname;
  if (with_uv == 0 || texture.empty()) {
    mesh.corner_uv.clear();
  } else {
    if (with_uv != corners)
      throw InputError(path + ": " + std::to_string(corners - with_uv) +
                       " face corners have no texture coordinate (vt) while others have; "
                       "export the mesh with texture coordinates on every face, or none");
    mesh.texture = (fs::path(path).parent_path() / texture).string();
    if (!fs::exists(mesh.texture))
      throw InputError(path + ": its texture " + mesh.texture +
                       " does not exist (map_Kd in the .mtl is relative to the OBJ's folder)");
  }
  if (const std::string error = mesh.Check(); !error.empty()) throw InputError(path + ": " + error);
  return mesh;
}

}  // namespace flue::io
