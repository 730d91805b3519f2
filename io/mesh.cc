#include "io/mesh.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/error.h"
#include "io/text_table.h"

namespace flue::io {

std::string Mesh::Check() const {
  if (!colors.empty() && colors.size() != vertices.size()) {
    return "mesh has " + std::to_string(colors.size()) + " colours for " +
           std::to_string(vertices.size()) + " vertices";
  }
  if (!normals.empty() && normals.size() != vertices.size()) {
    return "mesh has " + std::to_string(normals.size()) + " normals for " +
           std::to_string(vertices.size()) + " vertices";
  }
  const int n = static_cast<int>(vertices.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (faces[i].minCoeff() < 0 || faces[i].maxCoeff() >= n) {
      return "face " + std::to_string(i) + " refers to a vertex that does not exist";
    }
  }
  return {};
}

void WritePly(const std::string& path, const Mesh& mesh) {
  if (const std::string error = mesh.Check(); !error.empty()) throw InputError(path + ": " + error);
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes little endian");
  std::ofstream out = OpenForWriting(path);
  const bool colour = !mesh.colors.empty(), normals = !mesh.normals.empty();
  out << "ply\nformat binary_little_endian 1.0\ncomment written by flue\n";
  out << "element vertex " << mesh.vertices.size() << "\n";
  out << "property float x\nproperty float y\nproperty float z\n";
  if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
  if (colour) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (!mesh.faces.empty()) {
    out << "element face " << mesh.faces.size() << "\n";
    out << "property list uchar int vertex_indices\n";
  }
  out << "end_header\n";
  std::vector<char> buffer;
  buffer.reserve(mesh.vertices.size() * 15);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const char* xyz = reinterpret_cast<const char*>(mesh.vertices[i].data());
    buffer.insert(buffer.end(), xyz, xyz + 12);
    if (normals) {
      const char* n = reinterpret_cast<const char*>(mesh.normals[i].data());
      buffer.insert(buffer.end(), n, n + 12);
    }
    if (colour) {
      const char* rgb = reinterpret_cast<const char*>(mesh.colors[i].data());
      buffer.insert(buffer.end(), rgb, rgb + 3);
    }
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  buffer.clear();
  for (const Eigen::Vector3i& f : mesh.faces) {
    buffer.push_back(3);
    const char* idx = reinterpret_cast<const char*>(f.data());
    buffer.insert(buffer.end(), idx, idx + 12);
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  CloseChecked(out, path);
}

namespace {

struct PlyProperty {
  std::string name;
  std::string type;       // scalar type, or the item type of a list
  std::string list_size;  // non-empty for a list
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

int TypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" ||
      t == "float32") {
    return 4;
  }
  if (t == "double" || t == "float64") return 8;
  return 0;
}

double Decode(const char* p, const std::string& t) {
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return static_cast<double>(v);
  };
  if (t == "char" || t == "int8") return get(std::int8_t{});
  if (t == "uchar" || t == "uint8") return get(std::uint8_t{});
  if (t == "short" || t == "int16") return get(std::int16_t{});
  if (t == "ushort" || t == "uint16") return get(std::uint16_t{});
  if (t == "int" || t == "int32") return get(std::int32_t{});
  if (t == "uint" || t == "uint32") return get(std::uint32_t{});
  if (t == "float" || t == "float32") return get(float{});
  return get(double{});
}

// Reads one value, binary or ascii; false at the end of the data.
bool NextValue(std::istream& in, bool ascii, const std::string& type, double* value) {
  if (ascii) return static_cast<bool>(in >> *value);
  char bytes[8];
  const int size = TypeSize(type);
  if (!in.read(bytes, size)) return false;
  *value = Decode(bytes, type);
  return true;
}

void StoreVertexValue(Mesh& mesh, std::size_t i, const std::string& name, double v) {
  if (name == "x") mesh.vertices[i].x() = static_cast<float>(v);
  if (name == "y") mesh.vertices[i].y() = static_cast<float>(v);
  if (name == "z") mesh.vertices[i].z() = static_cast<float>(v);
  if (name == "nx") mesh.normals[i].x() = static_cast<float>(v);
  if (name == "ny") mesh.normals[i].y() = static_cast<float>(v);
  if (name == "nz") mesh.normals[i].z() = static_cast<float>(v);
  if (name == "red") mesh.colors[i][0] = static_cast<std::uint8_t>(v);
  if (name == "green") mesh.colors[i][1] = static_cast<std::uint8_t>(v);
  if (name == "blue") mesh.colors[i][2] = static_cast<std::uint8_t>(v);
}

struct PlyHeader {
  bool ascii = false;
  std::vector<PlyElement> elements;
};

// Reads the header up to end_header; `in` is left at the first data byte.
PlyHeader ReadPlyHeader(std::istream& in, const std::string& path) {
  std::string line;
  if (!std::getline(in, line) || Trim(line) != "ply") throw InputError(path + ": not a PLY file");
  bool header_ends = false;
  PlyHeader header;
  for (int number = 2; std::getline(in, line); ++number) {
    std::istringstream words{std::string(Trim(line))};
    std::string keyword;
    words >> keyword;
    const std::string at = path + ":" + std::to_string(number) + ": ";
    if (keyword == "format") {
      std::string format;
      words >> format;
      if (format == "ascii") {
        header.ascii = true;
      } else if (format != "binary_little_endian") {
        throw InputError(at + "PLY format '" + format +
                         "' is not supported (use ascii or binary_little_endian)");
      }
    } else if (keyword == "element") {
      PlyElement e;
      words >> e.name >> e.count;
      if (!words) throw InputError(at + "malformed element line");
      header.elements.push_back(e);
    } else if (keyword == "property") {
      if (header.elements.empty()) throw InputError(at + "property before any element");
      PlyProperty p;
      words >> p.type;
      if (p.type == "list") words >> p.list_size >> p.type;
      words >> p.name;
      if (!words || TypeSize(p.type) == 0 || (!p.list_size.empty() && TypeSize(p.list_size) == 0)) {
        throw InputError(at + "malformed property line");
      }
      header.elements.back().properties.push_back(p);
    } else if (keyword == "end_header") {
      header_ends = true;
      break;
    }
  }
  if (!header_ends) throw InputError(path + ": the PLY header has no end_header (truncated?)");
  return header;
}

std::ifstream OpenPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading (missing or unreadable)");
  return in;
}

}  // namespace

PlyCounts ReadPlyCounts(const std::string& path) {
  std::ifstream in = OpenPly(path);
  PlyCounts counts;
  for (const PlyElement& e : ReadPlyHeader(in, path).elements) {
    if (e.name == "vertex") counts.vertices = e.count;
    if (e.name == "face") counts.faces = e.count;
  }
  return counts;
}

Mesh ReadPly(const std::string& path) {
  std::ifstream in = OpenPly(path);
  const PlyHeader header = ReadPlyHeader(in, path);
  const bool ascii = header.ascii;
  const std::vector<PlyElement>& elements = header.elements;
  Mesh mesh;
  for (const PlyElement& e : elements) {
    const bool vertex = e.name == "vertex", face = e.name == "face";
    if (vertex) {
      mesh.vertices.assign(e.count, Eigen::Vector3f::Zero());
      for (const PlyProperty& p : e.properties) {
        if (p.name == "red") mesh.colors.assign(e.count, {0, 0, 0});
        if (p.name == "nx") mesh.normals.assign(e.count, Eigen::Vector3f::Zero());
      }
    }
    for (std::size_t i = 0; i < e.count; ++i) {
      for (const PlyProperty& p : e.properties) {
        double v = 0;
        if (p.list_size.empty()) {
          if (!NextValue(in, ascii, p.type, &v))
            throw InputError(path + ": truncated " + e.name + " data");
          if (vertex) StoreVertexValue(mesh, i, p.name, v);
          continue;
        }
        double n = 0;
        if (!NextValue(in, ascii, p.list_size, &n))
          throw InputError(path + ": truncated " + e.name + " data");
        std::vector<int> items(static_cast<std::size_t>(n));
        for (int& item : items) {
          if (!NextValue(in, ascii, p.type, &v))
            throw InputError(path + ": truncated " + e.name + " data");
          item = static_cast<int>(v);
        }
        if (face && p.name == "vertex_indices") {
          if (items.size() != 3)
            throw InputError(path + ": face " + std::to_string(i) + " is not a triangle");
          mesh.faces.emplace_back(items[0], items[1], items[2]);
        }
      }
    }
  }
  if (const std::string error = mesh.Check(); !error.empty()) throw InputError(path + ": " + error);
  return mesh;
}

}  // namespace flue::io
