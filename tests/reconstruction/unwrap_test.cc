#include "reconstruction/unwrap.h"

#include <cmath>

#include <gtest/gtest.h>

#include "io/error.h"
#include "io/wall_file.h"
#include "tests/support/wall_truth.h"
#include "simulation/chimney.h"
#include "simulation/ground_truth.h"

namespace flue::recon {
namespace {

double Area(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return 0.5 * std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
}

TEST(Unwrap, WallMapsToArcLengthAndHeightWithTheSeamSplit) {
  sim::ChimneyParams params = sim::PresetParams("industrial");
  params.ovality = 0;
  const sim::Chimney chimney(params, {});
  const io::Mesh mesh = sim::WallMesh(chimney, 0.05, {});
  io::ChimneyAxis axis;  // the chimney frame itself
  axis.radius_m = 2.75;
  axis.taper = -0.55 / 98;
  const UnwrappedMesh u = UnwrapMesh(mesh, axis);
  // Vertex (theta, z) lands at (theta * R(z), z).
  for (std::size_t i = 0; i < mesh.vertices.size(); i += 997) {
    const Eigen::Vector3d p = mesh.vertices[i].cast<double>();
    double theta = std::atan2(p.y(), p.x());
    if (theta < 0) theta += 2 * M_PI;
    EXPECT_NEAR(u.uv[i].x(), theta * axis.RadiusAt(p.z()), 1e-9);
    EXPECT_NEAR(u.uv[i].y(), p.z(), 1e-9);
    EXPECT_NEAR(u.radial_m[i], std::hypot(p.x(), p.y()) - axis.RadiusAt(p.z()), 1e-9);
  }
  // One column of quads crosses the seam: 2 triangles per row, each emitted twice.
  const std::size_t rows = static_cast<std::size_t>(std::lround(15.0 / 0.05));
  EXPECT_EQ(u.seam_faces, 2 * rows);
  EXPECT_EQ(u.faces.size(), mesh.faces.size() + u.seam_faces);
  // No face spans the image, and the faces cover the unwrapped wall once (plus
  // the seam column, which appears at both edges).
  double area = 0, widest = 0;
  for (const Eigen::Vector3i& f : u.faces) {
    const double lo = std::min({u.uv[f[0]].x(), u.uv[f[1]].x(), u.uv[f[2]].x()});
    const double hi = std::max({u.uv[f[0]].x(), u.uv[f[1]].x(), u.uv[f[2]].x()});
    widest = std::max(widest, hi - lo);
    area += Area(u.uv[f[0]], u.uv[f[1]], u.uv[f[2]]);
  }
  EXPECT_LT(widest, 0.2);
  const double expected = 2 * M_PI * (axis.RadiusAt(0) + axis.RadiusAt(15)) / 2 * 15;
  EXPECT_NEAR(area, expected, 0.01 * expected);
}

TEST(Unwrap, EmptyMeshIsAClearError) {
  EXPECT_THROW(UnwrapMesh({}, io::ChimneyAxis{}), InputError);
}

TEST(Unwrap, WallImagePointsUnwrapToTheirOwnPixel) {
  const io::WallImageGrid g = io::testing::TiltedWallGrid();
  io::Mesh mesh;
  std::vector<Eigen::Vector2d> uvs;
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(10.5, 20.5), Eigen::Vector2d(2000.25, 1500.75),
                                    Eigen::Vector2d(4000, 2999)}) {
    const Eigen::Vector2d uv = g.UvAt(px);
    EXPECT_LT((g.ImageAt(uv) - px).norm(), 1e-9);
    uvs.push_back(uv);
    mesh.vertices.push_back(g.WorldPoint(uv, 0.01).cast<float>());
  }
  mesh.faces.emplace_back(0, 1, 2);
  // The unwrap that made the image maps the 3D points back to (u, v).
  const recon::UnwrappedMesh unwrapped = recon::UnwrapMesh(mesh, g.axis);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(unwrapped.uv[i].x(), uvs[i].x(), 2e-5) << i;  // float vertices: ~10 um
    EXPECT_NEAR(unwrapped.uv[i].y(), uvs[i].y(), 2e-5) << i;
    EXPECT_NEAR(unwrapped.radial_m[i], 0.01, 2e-5) << i;
  }
  // Height and angle for the readout.
  const Eigen::Vector2d uv(0.5 * M_PI * g.axis.RadiusAt(6), 6);
  EXPECT_NEAR(g.ThetaDeg(uv), 90, 1e-9);
  // The inward normal points from the wall to the axis.
  const Eigen::Vector3d p = g.WorldPoint(uv);
  const Eigen::Vector3d towards_axis = g.WorldPoint(uv, -1) - p;
  EXPECT_GT(g.WorldInwardNormal(uv).dot(towards_axis.normalized()), 0.9999);
}

}  // namespace
}  // namespace flue::recon
