// Wavefront OBJ through tinyobjloader (io/mesh.h: ReadObj).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string_view>
#include <vector>

#include <tiny_obj_loader.h>

#include "io/error.h"
#include "io/mesh.h"
#include "io/text_lines.h"

namespace flue::io {
namespace {

// One corner's index field ("12", "-3", "" when absent) against the count of
// its kind read so far; `total` is the count in the whole file (an absolute
// index may name a later line's item, as most readers allow).
void CheckObjIndex(std::string_view field, const char* kind, std::int64_t so_far,
                   std::int64_t total, const std::string& at) {
  if (field.empty()) return;
  const std::optional<std::int64_t> index = ParseInt64(field);
  const bool relative = index && *index < 0;
  const std::int64_t limit = relative ? so_far : total;
  if (!index || *index == 0 || (relative ? -*index > limit : *index > limit))
    throw InputError(at + "face refers to " + kind + " " + std::string(field) + ", but the file " +
                     (relative ? "has " + std::to_string(limit) + " before this line"
                               : "has " + std::to_string(limit)) +
                     " (indices count from 1, negative ones back from this line)");
}

// tinyobjloader takes face indices as written: an index past the vertices or
// texture coordinates it read, or one beyond int's range (which it wraps),
// would reach the mesh as a wild read. Every corner is checked here first, by
// line.
void CheckObjIndices(const std::string& path) {
  const std::string content = ReadTextFile(path);
  const std::vector<TextLine> lines = SplitLines(content);
  std::int64_t total[3] = {0, 0, 0};  // v, vt, vn
  const auto kind_of = [](std::string_view word) {
    return word == "v" ? 0 : word == "vt" ? 1 : word == "vn" ? 2 : -1;
  };
  for (const TextLine& line : lines) {
    const std::vector<std::string_view> words = SplitFields(Trim(line.text), ' ');
    if (!words.empty() && kind_of(words[0]) >= 0) ++total[kind_of(words[0])];
  }
  static const char* const kKinds[3] = {"vertex", "texture coordinate (vt)", "normal (vn)"};
  std::int64_t so_far[3] = {0, 0, 0};
  for (const TextLine& line : lines) {
    const std::vector<std::string_view> words = SplitFields(Trim(line.text), ' ');
    if (words.empty()) continue;
    if (kind_of(words[0]) >= 0) ++so_far[kind_of(words[0])];
    if (words[0] != "f") continue;
    const std::string at = path + ":" + std::to_string(line.number) + ": ";
    for (std::size_t w = 1; w < words.size(); ++w) {
      std::string_view corner = words[w];
      for (int k = 0; k < 3; ++k) {
        const std::size_t slash = corner.find('/');
        const std::string_view field = corner.substr(0, slash);
        if (k == 0 && field.empty())
          throw InputError(at + "face corner '" + std::string(words[w]) + "' has no vertex index");
        CheckObjIndex(field, kKinds[k], so_far[k], total[k], at);
        if (slash == std::string_view::npos) break;
        corner.remove_prefix(slash + 1);
      }
    }
  }
}

}  // namespace

Mesh ReadObj(const std::string& path) {
  namespace fs = std::filesystem;
  if (!fs::exists(path)) throw InputError(path + ": cannot open for reading (missing)");
  CheckObjIndices(path);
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
        if (2 * t + 1 >= attrib.texcoords.size())  // CheckObjIndices' job; kept as a guard
          throw InputError(path + ": face " + std::to_string(mesh.faces.size()) +
                           " refers to a texture coordinate that does not exist");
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
