#include "io/mesh.h"

#include <gtest/gtest.h>

#include "flight_fixture.h"
#include "io/error.h"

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

}  // namespace
}  // namespace flue::io
