#include "io/mesh.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "io/error.h"
#include "io/text_lines.h"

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
  if (!corner_uv.empty() && corner_uv.size() != 3 * faces.size()) {
    return "mesh has " + std::to_string(corner_uv.size()) + " texture coordinates for " +
           std::to_string(faces.size()) + " faces (3 each)";
  }
  const int n = static_cast<int>(vertices.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (faces[i].minCoeff() < 0 || faces[i].maxCoeff() >= n) {
      return "face " + std::to_string(i) + " refers to a vertex that does not exist";
    }
  }
  return {};
}

std::size_t DropNonFiniteVertices(Mesh& mesh) {
  std::vector<int> index(mesh.vertices.size(), -1);
  int kept = 0;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (mesh.vertices[v].allFinite()) index[v] = kept++;
  const std::size_t dropped = mesh.vertices.size() - static_cast<std::size_t>(kept);
  if (dropped == 0) return 0;
  const auto compact = [&](auto& values) {
    if (values.size() != index.size()) return;
    std::size_t to = 0;
    for (std::size_t v = 0; v < values.size(); ++v)
      if (index[v] >= 0) values[to++] = values[v];
    values.resize(to);
  };
  compact(mesh.vertices);
  compact(mesh.colors);
  compact(mesh.normals);
  const bool uv = mesh.corner_uv.size() == 3 * mesh.faces.size();
  std::size_t to = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    bool valid = true;
    for (int c = 0; c < 3; ++c)
      valid = valid && face[c] >= 0 && static_cast<std::size_t>(face[c]) < index.size() &&
              index[static_cast<std::size_t>(face[c])] >= 0;
    if (!valid) continue;
    for (int c = 0; c < 3; ++c) {
      mesh.faces[to][c] = index[static_cast<std::size_t>(face[c])];
      if (uv) mesh.corner_uv[3 * to + static_cast<std::size_t>(c)] =
          mesh.corner_uv[3 * f + static_cast<std::size_t>(c)];
    }
    ++to;
  }
  mesh.faces.resize(to);
  if (uv) mesh.corner_uv.resize(3 * to);
  return dropped;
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

enum class PlyType { kNone, kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

PlyType ParseType(const std::string& t) {
  if (t == "char" || t == "int8") return PlyType::kInt8;
  if (t == "uchar" || t == "uint8") return PlyType::kUint8;
  if (t == "short" || t == "int16") return PlyType::kInt16;
  if (t == "ushort" || t == "uint16") return PlyType::kUint16;
  if (t == "int" || t == "int32") return PlyType::kInt32;
  if (t == "uint" || t == "uint32") return PlyType::kUint32;
  if (t == "float" || t == "float32") return PlyType::kFloat32;
  if (t == "double" || t == "float64") return PlyType::kFloat64;
  return PlyType::kNone;
}

int TypeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
    case PlyType::kNone:
      break;
  }
  return 0;
}

double Decode(const char* p, PlyType t) {
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return static_cast<double>(v);
  };
  switch (t) {
    case PlyType::kInt8:
      return get(std::int8_t{});
    case PlyType::kUint8:
      return get(std::uint8_t{});
    case PlyType::kInt16:
      return get(std::int16_t{});
    case PlyType::kUint16:
      return get(std::uint16_t{});
    case PlyType::kInt32:
      return get(std::int32_t{});
    case PlyType::kUint32:
      return get(std::uint32_t{});
    case PlyType::kFloat32:
      return get(float{});
    default:
      return get(double{});
  }
}

// What a vertex property is for.
enum class Role { kSkip, kX, kY, kZ, kNx, kNy, kNz, kRed, kGreen, kBlue, kFaceIndices };

Role RoleOf(const std::string& element, const std::string& name) {
  if (element == "face")
    return name == "vertex_indices" || name == "vertex_index" ? Role::kFaceIndices : Role::kSkip;
  if (element != "vertex") return Role::kSkip;
  static const std::pair<const char*, Role> kRoles[] = {
      {"x", Role::kX},     {"y", Role::kY},         {"z", Role::kZ},
      {"nx", Role::kNx},   {"ny", Role::kNy},       {"nz", Role::kNz},
      {"red", Role::kRed}, {"green", Role::kGreen}, {"blue", Role::kBlue}};
  for (const auto& [n, role] : kRoles)
    if (name == n) return role;
  return Role::kSkip;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kNone;       // scalar type, or the item type of a list
  PlyType list_size = PlyType::kNone;  // set for a list
  Role role = Role::kSkip;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  int line = 0;  // of its element line, for messages
  std::vector<PlyProperty> properties;
  bool Has(Role role) const {
    for (const PlyProperty& p : properties)
      if (p.role == role) return true;
    return false;
  }
  bool HasColour() const { return Has(Role::kRed) || Has(Role::kGreen) || Has(Role::kBlue); }
  bool HasNormals() const { return Has(Role::kNx) || Has(Role::kNy) || Has(Role::kNz); }
  // The fewest bytes an item can take: a binary item its scalars and list
  // sizes (a list may be empty); an ascii one a character and a separator per
  // scalar or list size.
  std::size_t MinItemBytes(bool ascii) const {
    std::size_t size = 0;
    for (const PlyProperty& p : properties)
      size += ascii ? 2
                    : static_cast<std::size_t>(
                          TypeSize(p.list_size != PlyType::kNone ? p.list_size : p.type));
    return size;
  }
  // Bytes per item in binary, or 0 when a list makes items vary.
  std::size_t BinaryItemSize() const {
    std::size_t size = 0;
    for (const PlyProperty& p : properties) {
      if (p.list_size != PlyType::kNone) return 0;
      size += static_cast<std::size_t>(TypeSize(p.type));
    }
    return size;
  }
};

struct PlyHeader {
  bool ascii = false;
  std::vector<PlyElement> elements;
  std::streamoff data_start = 0;
  const PlyElement* Find(const std::string& name) const {
    for (const PlyElement& e : elements)
      if (e.name == name) return &e;
    return nullptr;
  }
};

std::ifstream OpenPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading (missing or unreadable)");
  return in;
}

// The one rule for counts from a header: every declared item must fit in the
// bytes that follow it, so nothing is sized by a count the file cannot hold
// (a count of 10^9 in a 200-byte file, or 2^64 - 1).
void CheckCountsFitFile(const std::string& path, PlyHeader& header) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw IoError(path + ": cannot read its size: " + ec.message());
  const std::size_t data = size - std::min<std::uintmax_t>(size, header.data_start);
  // An ascii file's last number needs no separator.
  std::size_t left = data + (header.ascii ? 1 : 0);
  for (const PlyElement& e : header.elements) {
    if (e.count == 0) continue;
    const std::size_t item = e.MinItemBytes(header.ascii);
    const std::string at = path + ":" + std::to_string(e.line) + ": element " + e.name + " ";
    if (item == 0) throw InputError(at + "has items but no properties");
    if (e.count > left / item)
      throw InputError(at + "declares " + std::to_string(e.count) + " items of at least " +
                       std::to_string(item) + " bytes, but the file holds " + std::to_string(data) +
                       " bytes after its header (truncated, or a wrong count)");
    left -= e.count * item;
  }
}

// Reads the header up to end_header.
PlyHeader ReadPlyHeader(const std::string& path) {
  std::ifstream in = OpenPly(path);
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
      std::string count;
      words >> e.name >> count;
      if (!words) throw InputError(at + "malformed element line");
      const std::optional<std::int64_t> n = ParseInt64(count);
      if (!n || *n < 0)
        throw InputError(at + "element " + e.name + " declares '" + count +
                         "' items, which is not a count");
      e.count = static_cast<std::size_t>(*n);
      e.line = number;
      header.elements.push_back(e);
    } else if (keyword == "property") {
      if (header.elements.empty()) throw InputError(at + "property before any element");
      PlyProperty p;
      std::string type, list_size;
      words >> type;
      if (type == "list") words >> list_size >> type;
      words >> p.name;
      p.type = ParseType(type);
      if (!list_size.empty()) p.list_size = ParseType(list_size);
      if (!words || p.type == PlyType::kNone ||
          (!list_size.empty() && p.list_size == PlyType::kNone)) {
        throw InputError(at + "malformed property line");
      }
      p.role = RoleOf(header.elements.back().name, p.name);
      header.elements.back().properties.push_back(p);
    } else if (keyword == "end_header") {
      header_ends = true;
      break;
    }
  }
  if (!header_ends) throw InputError(path + ": the PLY header has no end_header (truncated?)");
  header.data_start = in.tellg();
  CheckCountsFitFile(path, header);
  return header;
}

// The data section, read through a buffer.
class PlyCursor {
 public:
  PlyCursor(const std::string& path, const PlyHeader& header)
      : path_(path), in_(OpenPly(path)), ascii_(header.ascii) {
    in_.seekg(header.data_start);
  }

  double Next(PlyType type, const std::string& element) {
    if (ascii_) {
      double v = 0;
      if (!(in_ >> v)) Truncated(element);
      return v;
    }
    const auto size = static_cast<std::size_t>(TypeSize(type));
    if (end_ - pos_ < size && !Fill(size)) Truncated(element);
    const double v = Decode(buffer_.data() + pos_, type);
    pos_ += size;
    return v;
  }

  // Past every item of `e`.
  void Skip(const PlyElement& e) {
    const std::size_t item = e.BinaryItemSize();
    if (ascii_ || item == 0) {
      ForEachItem(e, [](std::size_t, const PlyProperty&, double) {});
      return;
    }
    std::size_t bytes = item * e.count;
    const std::size_t buffered = std::min(bytes, end_ - pos_);
    pos_ += buffered;
    bytes -= buffered;
    if (bytes > 0) in_.seekg(static_cast<std::streamoff>(bytes), std::ios::cur);
  }

  // Calls value(item, property, v) for every scalar and every list entry of `e`.
  template <class Value>
  void ForEachItem(const PlyElement& e, Value&& value) {
    for (std::size_t i = 0; i < e.count; ++i)
      for (const PlyProperty& p : e.properties) {
        if (p.list_size == PlyType::kNone) {
          value(i, p, Next(p.type, e.name));
          continue;
        }
        const double n = Next(p.list_size, e.name);
        if (!(n >= 0)) Truncated(e.name);
        // An ASCII list length may be written beyond its declared type (and int).
        if (n > std::numeric_limits<int>::max())
          throw InputError(path_ + ": " + e.name + " " + std::to_string(i) + " has a list of " +
                           FormatDouble(n) + " entries, which is not a count");
        for (int k = 0; k < static_cast<int>(n); ++k) value(i, p, Next(p.type, e.name));
        if (p.role == Role::kFaceIndices && n != 3)
          throw InputError(path_ + ": face " + std::to_string(i) +
                           " is not a triangle; triangulate the mesh first (MeshLab: Filters > "
                           "Polygonal and Quad Mesh > Turn into a Pure-Triangular mesh)");
      }
  }

 private:
  [[noreturn]] void Truncated(const std::string& element) const {
    throw InputError(path_ + ": truncated " + element + " data");
  }
  bool Fill(std::size_t need) {
    std::memmove(buffer_.data(), buffer_.data() + pos_, end_ - pos_);
    end_ -= pos_;
    pos_ = 0;
    in_.read(buffer_.data() + end_, static_cast<std::streamsize>(buffer_.size() - end_));
    end_ += static_cast<std::size_t>(in_.gcount());
    return end_ >= need;
  }

  std::string path_;
  std::ifstream in_;
  bool ascii_;
  std::vector<char> buffer_ = std::vector<char>(1 << 20);
  std::size_t pos_ = 0, end_ = 0;
};

// Reads element `name` in blocks of at most `block_size` items, skipping the
// elements before it; `flush(first, count)` takes each block.
template <class Value, class Flush>
void ReadElementBlocks(const std::string& path, const PlyHeader& header, const std::string& name,
                       std::size_t block_size, Value&& value, Flush&& flush) {
  PlyCursor cursor(path, header);
  for (const PlyElement& e : header.elements) {
    if (e.name != name) {
      cursor.Skip(e);
      continue;
    }
    std::size_t first = 0;
    cursor.ForEachItem(e, [&](std::size_t i, const PlyProperty& p, double v) {
      if (i - first == block_size) {
        flush(first, block_size);
        first = i;
      }
      value(i - first, p, v);
    });
    if (e.count > 0) flush(first, e.count - first);
    return;
  }
}

// A double beyond float's range becomes an infinity (the cast itself would be
// undefined behaviour).
float NarrowToFloat(double v) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (v > kMax) return std::numeric_limits<float>::infinity();
  if (v < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(v);
}

// Vertex blocks into `block` (vertices, colours and normals as the file has them).
void ReadVertexBlocks(const std::string& path, const PlyHeader& header, std::size_t block_size,
                      const std::function<void(std::size_t first, Mesh& block)>& take) {
  const PlyElement* e = header.Find("vertex");
  if (e == nullptr) return;
  Mesh block;
  const std::size_t n = std::min(block_size, e->count);
  const auto reset = [&] {
    block.vertices.assign(n, Eigen::Vector3f::Zero());
    if (e->HasColour()) block.colors.assign(n, {0, 0, 0});
    if (e->HasNormals()) block.normals.assign(n, Eigen::Vector3f::Zero());
  };
  reset();
  ReadElementBlocks(
      path, header, "vertex", block_size,
      [&](std::size_t i, const PlyProperty& p, double v) {
        // Roles come in runs: x y z, nx ny nz, red green blue.
        const int role = static_cast<int>(p.role);
        if (p.role >= Role::kX && p.role <= Role::kZ) {
          block.vertices[i][role - static_cast<int>(Role::kX)] = NarrowToFloat(v);
        } else if (p.role >= Role::kNx && p.role <= Role::kNz) {
          block.normals[i][role - static_cast<int>(Role::kNx)] = NarrowToFloat(v);
        } else if (p.role >= Role::kRed && p.role <= Role::kBlue) {
          // A colour stored wider than uchar (int, float) is clamped, not wrapped
          // (a cast out of range is undefined).
          block.colors[i][role - static_cast<int>(Role::kRed)] =
              static_cast<std::uint8_t>(v >= 255 ? 255
                                        : v > 0  ? v
                                                 : 0);
        }
      },
      [&](std::size_t first, std::size_t count) {
        block.vertices.resize(count);
        if (!block.colors.empty()) block.colors.resize(count);
        if (!block.normals.empty()) block.normals.resize(count);
        take(first, block);
        if (first + count < e->count) reset();
      });
}

void ReadFaceBlocks(
    const std::string& path, const PlyHeader& header, std::size_t block_size,
    const std::function<void(std::size_t first, std::vector<Eigen::Vector3i>&)>& take) {
  const PlyElement* e = header.Find("face");
  if (e == nullptr) return;
  std::vector<Eigen::Vector3i> faces(std::min(block_size, e->count), Eigen::Vector3i::Zero());
  std::size_t last = SIZE_MAX, block_first = 0;
  int corner = 0;
  ReadElementBlocks(
      path, header, "face", block_size,
      [&](std::size_t i, const PlyProperty& p, double v) {
        if (p.role != Role::kFaceIndices) return;
        if (i != last) corner = 0;
        last = i;
        if (!(v >= 0 && v <= std::numeric_limits<int>::max() && v == std::floor(v)))
          throw InputError(path + ": face " + std::to_string(block_first + i) +
                           " has vertex index " + FormatDouble(v) + ", which is not an index");
        if (corner < 3) faces[i][corner++] = static_cast<int>(v);
      },
      [&](std::size_t first, std::size_t count) {
        faces.resize(count);
        take(first, faces);
        block_first = first + count;
        if (first + count < e->count) faces.assign(block_size, Eigen::Vector3i::Zero());
        last = SIZE_MAX;
      });
}

}  // namespace

PlyCounts ReadPlyCounts(const std::string& path) {
  PlyCounts counts;
  for (const PlyElement& e : ReadPlyHeader(path).elements) {
    if (e.name == "vertex") counts.vertices = e.count;
    if (e.name == "face") counts.faces = e.count;
  }
  return counts;
}

Mesh ReadPly(const std::string& path) {
  const PlyHeader header = ReadPlyHeader(path);
  Mesh mesh;
  ReadVertexBlocks(path, header, SIZE_MAX, [&](std::size_t, Mesh& block) {
    mesh.vertices = std::move(block.vertices);
    mesh.colors = std::move(block.colors);
    mesh.normals = std::move(block.normals);
  });
  ReadFaceBlocks(path, header, SIZE_MAX, [&](std::size_t, std::vector<Eigen::Vector3i>& faces) {
    mesh.faces = std::move(faces);
  });
  if (const std::string error = mesh.Check(); !error.empty()) throw InputError(path + ": " + error);
  return mesh;
}

void MeshInMemory::ForEachVertexBlock(const VertexBlock& block) const {
  if (!mesh_.vertices.empty()) block(0, mesh_.vertices, mesh_.colors);
}

void MeshInMemory::ForEachFaceBlock(const FaceBlock& block) const {
  if (!mesh_.faces.empty()) block(0, mesh_.faces, mesh_.corner_uv);
}

struct PlyMeshBlocks::Layout {
  PlyHeader header;
};

PlyMeshBlocks::PlyMeshBlocks(std::string path, std::size_t block_size)
    : path_(std::move(path)),
      block_size_(std::max<std::size_t>(block_size, 1)),
      layout_(std::make_unique<Layout>(Layout{ReadPlyHeader(path_)})) {}

PlyMeshBlocks::~PlyMeshBlocks() = default;

PlyCounts PlyMeshBlocks::counts() const {
  PlyCounts counts;
  if (const PlyElement* e = layout_->header.Find("vertex")) counts.vertices = e->count;
  if (const PlyElement* e = layout_->header.Find("face")) counts.faces = e->count;
  return counts;
}

bool PlyMeshBlocks::has_colour() const {
  const PlyElement* e = layout_->header.Find("vertex");
  return e != nullptr && e->HasColour();
}

void PlyMeshBlocks::ForEachVertexBlock(const VertexBlock& block) const {
  ReadVertexBlocks(path_, layout_->header, block_size_,
                   [&](std::size_t first, Mesh& b) { block(first, b.vertices, b.colors); });
}

void PlyMeshBlocks::ForEachFaceBlock(const FaceBlock& block) const {
  ReadFaceBlocks(
      path_, layout_->header, block_size_,
      [&](std::size_t first, std::vector<Eigen::Vector3i>& faces) { block(first, faces, {}); });
}

}  // namespace flue::io
