#include "io/mesh.h"

#include <functional>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "io/error.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

using testing::TempDir;

Mesh Tetrahedron() {
  Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1.5f}};
  mesh.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {10, 20, 30}};
  mesh.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  return mesh;
}

// A NaN vertex (as COLMAP's poisson_mesher wrote one) goes with its faces; the
// rest keep their colours, normals, texture coordinates and shape.
TEST(Mesh, NonFiniteVerticesAreDroppedWithTheirFaces) {
  Mesh m;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {nan, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  m.colors = {{1, 1, 1}, {2, 2, 2}, {3, 3, 3}, {4, 4, 4}, {5, 5, 5}};
  m.normals.assign(5, Eigen::Vector3f(0, 0, 1));
  m.faces = {{0, 1, 3}, {1, 2, 4}, {1, 4, 3}};
  m.corner_uv = {{0, 0}, {1, 0}, {0, 1}, {1, 0}, {9, 9}, {1, 1}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_EQ(DropNonFiniteVertices(m), 1u);
  EXPECT_EQ(m.Check(), "");
  ASSERT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.colors[2].x(), 4);
  ASSERT_EQ(m.faces.size(), 2u);
  EXPECT_EQ(m.faces[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(m.faces[1], Eigen::Vector3i(1, 3, 2));  // 1, 4, 3 renumbered
  ASSERT_EQ(m.corner_uv.size(), 6u);
  EXPECT_EQ(m.corner_uv[3], Eigen::Vector2f(1, 0));
  EXPECT_EQ(m.corner_uv[4], Eigen::Vector2f(1, 1));
  EXPECT_EQ(DropNonFiniteVertices(m), 0u);  // nothing left to drop
}

TEST(Mesh, BinaryPlyRoundTrip) {
  TempDir dir;
  WritePly(dir / "t.ply", Tetrahedron());
  const Mesh back = ReadPly(dir / "t.ply");
  EXPECT_EQ(back.vertices, Tetrahedron().vertices);
  EXPECT_EQ(back.colors, Tetrahedron().colors);
  EXPECT_EQ(back.faces, Tetrahedron().faces);
  // Header as MeshLab and COLMAP expect it.
  const std::string text = testing::ReadFile(dir / "t.ply");
  EXPECT_EQ(text.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(text.find("property list uchar int vertex_indices\nend_header\n"), std::string::npos);
}

TEST(Mesh, ReadsAsciiPlyWithDoublesAndExtraProperties) {
  TempDir dir;
  testing::WriteFile(
      dir / "a.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "element face 1\nproperty list uchar uint vertex_indices\nend_header\n"
      "0 0 0 0 0 1\n1 0 0 0 0 1\n0 2 0 0 0 1\n3 0 1 2\n");
  const Mesh mesh = ReadPly(dir / "a.ply");
  ASSERT_EQ(mesh.vertices.size(), 3u);
  EXPECT_EQ(mesh.vertices[2].y(), 2.0f);
  EXPECT_TRUE(mesh.colors.empty());
  ASSERT_EQ(mesh.faces.size(), 1u);
  EXPECT_EQ(mesh.faces[0], Eigen::Vector3i(0, 1, 2));
}

TEST(Mesh, MalformedPlyIsNamed) {
  TempDir dir;
  testing::WriteFile(dir / "t.ply", "ply\nformat binary_big_endian 1.0\nend_header\n");
  EXPECT_THROW(ReadPly(dir / "t.ply"), InputError);
  WritePly(dir / "ok.ply", Tetrahedron());
  const std::string full = testing::ReadFile(dir / "ok.ply");
  testing::WriteFile(dir / "cut.ply", full.substr(0, full.size() - 10));
  try {
    ReadPly(dir / "cut.ply");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated face data"), std::string::npos) << e.what();
  }
  Mesh bad = Tetrahedron();
  bad.faces.push_back({0, 1, 9});
  EXPECT_THROW(WritePly(dir / "bad.ply", bad), InputError);
}

// The one rule for counts from a header: a count the file's bytes cannot
// hold is refused by ReadPlyCounts, ReadPly and PlyMeshBlocks alike, before
// anything is sized by it; a binary file may hold exactly what it declares.
TEST(Mesh, PlyCountsMustFitTheFile) {
  io::testing::TempDir dir;
  Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}};
  WritePly(dir / "m.ply", mesh);
  EXPECT_EQ(ReadPlyCounts(dir / "m.ply").vertices, 3u);
  io::testing::ReplaceInFile(dir / "m.ply", "element vertex 3", "element vertex 1000");
  for (const auto& read : std::vector<std::function<void()>>{
           [&] { ReadPlyCounts(dir / "m.ply"); }, [&] { ReadPly(dir / "m.ply"); },
           [&] { PlyMeshBlocks blocks(dir / "m.ply"); }}) {
    try {
      read();
      ADD_FAILURE() << "1000 vertices of 12 bytes read from 49 bytes";
    } catch (const InputError& e) {
      EXPECT_NE(
          std::string(e.what()).find("m.ply:4: element vertex declares 1000 items of at least "
                                     "12 bytes, but the file holds 49 bytes"),
          std::string::npos)
          << e.what();
    }
  }
}

TEST(Mesh, PlyInBlocksEqualsTheWholeMesh) {
  TempDir dir;
  Mesh mesh;
  for (int i = 0; i < 50; ++i) {
    mesh.vertices.emplace_back(static_cast<float>(i), 0.5f * static_cast<float>(i), 1.0f);
    mesh.colors.push_back({static_cast<std::uint8_t>(i), 7, static_cast<std::uint8_t>(200 - i)});
  }
  for (int i = 0; i + 2 < 50; ++i) mesh.faces.emplace_back(i, i + 1, i + 2);
  WritePly(dir / "m.ply", mesh);
  for (const std::size_t block :
       {std::size_t{1}, std::size_t{7}, std::size_t{48}, std::size_t{1000}}) {
    const PlyMeshBlocks blocks(dir / "m.ply", block);
    EXPECT_EQ(blocks.counts().vertices, 50u);
    EXPECT_EQ(blocks.counts().faces, 48u);
    EXPECT_TRUE(blocks.has_colour());
    Mesh back;
    std::size_t calls = 0;
    blocks.ForEachVertexBlock([&](std::size_t first, const std::vector<Eigen::Vector3f>& v,
                                  const std::vector<MeshBlocks::Rgb>& c) {
      EXPECT_EQ(first, back.vertices.size());
      EXPECT_LE(v.size(), block);
      back.vertices.insert(back.vertices.end(), v.begin(), v.end());
      back.colors.insert(back.colors.end(), c.begin(), c.end());
      ++calls;
    });
    blocks.ForEachFaceBlock([&](std::size_t first, const std::vector<Eigen::Vector3i>& f,
                                const std::vector<Eigen::Vector2f>& uv) {
      EXPECT_TRUE(uv.empty());
      EXPECT_EQ(first, back.faces.size());
      back.faces.insert(back.faces.end(), f.begin(), f.end());
    });
    EXPECT_EQ(calls, (50 + block - 1) / block);
    EXPECT_EQ(back.vertices, mesh.vertices) << block;
    EXPECT_EQ(back.colors, mesh.colors) << block;
    EXPECT_EQ(back.faces, mesh.faces) << block;
  }
  // Faces after an element of lists that has to be read through, in ascii.
  testing::WriteFile(dir / "a.ply",
                     "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                     "property float z\nelement material 2\nproperty list uchar int ids\n"
                     "element face 1\nproperty list uchar int vertex_index\nend_header\n"
                     "0 0 0\n1 0 0\n0 1 0\n2 5 6\n0\n3 2 1 0\n");
  std::vector<Eigen::Vector3i> faces;
  PlyMeshBlocks(dir / "a.ply", 1)
      .ForEachFaceBlock([&](std::size_t, const std::vector<Eigen::Vector3i>& f,
                            const std::vector<Eigen::Vector2f>&) { faces = f; });
  EXPECT_EQ(faces, std::vector<Eigen::Vector3i>{Eigen::Vector3i(2, 1, 0)});
}

TEST(Mesh, ObjWithATextureAsFlueFastWritesIt) {
  TempDir dir;
  testing::WriteFile(dir / "m.mtl", "newmtl wall\nKd 1 1 1\nmap_Kd atlas.png\n");
  testing::WriteFile(dir / "atlas.png", "not read here");
  // A quad face, which the reader triangulates.
  testing::WriteFile(dir / "m.obj",
                     "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                     "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl wall\nf 1/1 2/2 3/3 4/4\n");
  const Mesh mesh = ReadObj(dir / "m.obj");
  ASSERT_EQ(mesh.vertices.size(), 4u);
  ASSERT_EQ(mesh.faces.size(), 2u);
  ASSERT_EQ(mesh.corner_uv.size(), 6u);
  for (int f = 0; f < 2; ++f)  // each corner keeps its own vt (here vt = xy)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(mesh.corner_uv[3 * f + k], mesh.vertices[mesh.faces[f][k]].head<2>());
  EXPECT_EQ(mesh.texture, dir / "atlas.png");
  EXPECT_TRUE(mesh.colors.empty());
  EXPECT_EQ(MeshInMemory(mesh).texture(), dir / "atlas.png");
  // A missing texture and a missing file are named.
  testing::WriteFile(dir / "n.mtl", "newmtl wall\nmap_Kd gone.png\n");
  testing::WriteFile(dir / "n.obj",
                     "mtllib n.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\n"
                     "vt 1 1\nusemtl wall\nf 1/1 2/2 3/3\n");
  try {
    ReadObj(dir / "n.obj");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gone.png does not exist"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadObj(dir / "absent.obj"), InputError);
}

}  // namespace
}  // namespace flue::io
