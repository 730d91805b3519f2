// Inputs the libFuzzer harness ply_fuzzer (tests/fuzz) found, as regression
// tests: each was an undefined cast before (UBSan). The OBJ texture index
// and the PLY face index beyond int it found too are issue 28's cases 1 and 2,
// tested with their fix (9d4ff92).

#include <cmath>

#include <gtest/gtest.h>

#include "io/error.h"
#include "io/mesh.h"
#include "io/mesh_file.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

std::string AsciiPly(const std::string& vertex_properties, const std::string& vertex_rows,
                     const std::string& face_rows, int faces) {
  return "ply\nformat ascii 1.0\nelement vertex 3\n" + vertex_properties + "element face " +
         std::to_string(faces) + "\nproperty list uchar uint vertex_indices\nend_header\n" +
         vertex_rows + face_rows;
}

// ply_fuzzer: a colour stored as int 256 was cast to uchar (undefined); now clamped.
TEST(MeshFuzzFindings, PlyColourWiderThanUcharIsClamped) {
  testing::TempDir dir;
  testing::WriteFile(dir / "c.ply",
                     AsciiPly("property float x\nproperty float y\nproperty float z\n"
                              "property int red\nproperty int green\nproperty int blue\n",
                              "0 0 0 256 -3 7\n1 0 0 0 0 0\n0 1 0 0 0 0\n", "3 0 1 2\n", 1));
  const Mesh mesh = ReadMeshFile(dir / "c.ply");
  ASSERT_EQ(mesh.colors.size(), 3u);
  EXPECT_EQ(mesh.colors[0][0], 255);
  EXPECT_EQ(mesh.colors[0][1], 0);
  EXPECT_EQ(mesh.colors[0][2], 7);
}

// A double beyond float's range was cast to float (undefined); now an infinity.
TEST(MeshFuzzFindings, PlyCoordinateBeyondFloatBecomesInfinite) {
  testing::TempDir dir;
  testing::WriteFile(dir / "d.ply",
                     AsciiPly("property double x\nproperty double y\nproperty double z\n",
                              "1e300 0 0\n1 -1e300 0\n0 1 0\n", "", 0));
  const Mesh mesh = ReadMeshFile(dir / "d.ply");
  EXPECT_TRUE(std::isinf(mesh.vertices[0].x()) && mesh.vertices[0].x() > 0);
  EXPECT_TRUE(std::isinf(mesh.vertices[1].y()) && mesh.vertices[1].y() < 0);
}

// An ASCII list length of 7.8e100 was cast to int (undefined); now refused.
TEST(MeshFuzzFindings, PlyListLengthBeyondIntIsRefused) {
  testing::TempDir dir;
  testing::WriteFile(dir / "l.ply",
                     AsciiPly("property float x\nproperty float y\nproperty float z\n",
                              "0 0 0\n1 0 0\n0 1 0\n", "7.8e100 0 1 2\n", 1));
  try {
    ReadMeshFile(dir / "l.ply");
    FAIL() << "a list of 7.8e100 entries was read";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("l.ply: face 0 has a list of"), std::string::npos) << what;
    EXPECT_NE(what.find("which is not a count"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace flue::io
