#include "vtk/vtk_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "io/error.h"
#include "tests/support/flight_fixture.h"

namespace flue::vtk {
namespace {

using io::testing::TempDir;

// A 4 m x 2 m quarter cylinder of radius 2 m: 200 x 100 cells, two faces each.
io::Mesh CurvedSheet() {
  io::Mesh mesh;
  const int nx = 201, ny = 101;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double t = i * 0.01;
      mesh.vertices.emplace_back(2 * std::cos(t), 2 * std::sin(t), j * 0.02);
      mesh.colors.emplace_back(static_cast<std::uint8_t>(i), 100, 50);
    }
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = j * nx + i;
      mesh.faces.emplace_back(a, a + 1, a + nx + 1);
      mesh.faces.emplace_back(a, a + nx + 1, a + nx);
    }
  return mesh;
}

TEST(VtkMesh, DecimationKeepsTheSurfaceAndItsColours) {
  const io::Mesh mesh = CurvedSheet();
  DecimationSummary s;
  const io::Mesh small = DecimateMesh(mesh, 4000, &s);
  EXPECT_LE(small.faces.size(), 4000u);
  EXPECT_GE(small.faces.size(), 2000u);  // not far below what was asked
  EXPECT_EQ(s.faces_in, mesh.faces.size());
  EXPECT_EQ(s.faces_out, small.faces.size());
  EXPECT_TRUE(small.Check().empty()) << small.Check();
  ASSERT_EQ(small.colors.size(), small.vertices.size());
  EXPECT_GT(s.mean_edge_m, 0.02);  // coarser than the input's cells
  // The red channel follows the angle (i = 100 t, 2 cm of wall a unit): each
  // vertex keeps the colour of its place, to about a cell of the input.
  double colour_error = 0, worst = 0;
  for (std::size_t i = 0; i < small.vertices.size(); ++i) {
    const Eigen::Vector3f& v = small.vertices[i];
    EXPECT_NEAR(std::hypot(v.x(), v.y()), 2.0, 0.002);  // on the cylinder within 2 mm
    const double e = std::abs(small.colors[i][0] - 100 * std::atan2(v.y(), v.x()));
    colour_error += e / static_cast<double>(small.vertices.size());
    worst = std::max(worst, e);
  }
  std::printf("%zu -> %zu faces in %.2f s, mean edge %.1f mm, red off by %.2f (worst %.1f)\n",
              s.faces_in, s.faces_out, s.seconds, 1000 * s.mean_edge_m, colour_error, worst);
  EXPECT_LT(colour_error, 1.0);
  EXPECT_LE(worst, 2.0);
  EXPECT_EQ(DecimateMesh(mesh, mesh.faces.size()).faces.size(), mesh.faces.size());
  EXPECT_THROW(DecimateMesh(mesh, 0), InputError);
}

TEST(VtkMesh, VtpRoundTripKeepsTrianglesColoursAndScalars) {
  TempDir dir;
  io::Mesh mesh = CurvedSheet();
  PointScalar deviation{"deviation_mm", {}};
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    deviation.values.push_back(i % 7 == 0 ? NAN : 0.25f * static_cast<float>(i % 40));
  const std::string path = dir / "wall.vtp";
  WriteVtp(path, mesh, {deviation});
  std::vector<PointScalar> scalars;
  const io::Mesh back = ReadVtp(path, &scalars);
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size());
  ASSERT_EQ(back.faces.size(), mesh.faces.size());
  EXPECT_EQ(back.faces[1234], mesh.faces[1234]);
  EXPECT_EQ(back.vertices[777], mesh.vertices[777]);
  ASSERT_EQ(back.colors.size(), mesh.colors.size());
  EXPECT_EQ(back.colors[150], mesh.colors[150]);
  ASSERT_EQ(scalars.size(), 1u);
  EXPECT_EQ(scalars[0].name, "deviation_mm");
  ASSERT_EQ(scalars[0].values.size(), deviation.values.size());
  EXPECT_TRUE(std::isnan(scalars[0].values[0]));
  EXPECT_FLOAT_EQ(scalars[0].values[41], deviation.values[41]);
  // A scalar of the wrong size, a file that is not PolyData.
  EXPECT_THROW(WriteVtp(dir / "bad.vtp", mesh, {{"x", {1.0f}}}), InputError);
  EXPECT_THROW(ReadVtp(dir / "none.vtp"), InputError);
}

}  // namespace
}  // namespace flue::vtk
