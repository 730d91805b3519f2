#include "reconstruction/deviation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "io/error.h"
#include "reconstruction/unwrap.h"
#include "simulation/chimney.h"
#include "simulation/ground_truth.h"

namespace flue::recon {
namespace {

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

// A 3 m brick section with 1.5 % ovality (±4 cm), a 2 cm mesh: after the
// deviation layer the ovality is gone and the 8 mm mortar joints remain.
TEST(Deviation, OvalityGoesJointsStay) {
  sim::ChimneyParams params = sim::PresetParams("industrial");
  params.z_max_m = 3.0;
  params.soot = false;
  params.ladder_theta_rad.reset();
  const sim::Chimney chimney(params, {});
  const io::Mesh mesh = sim::WallMesh(chimney, 0.02, {});
  io::ChimneyAxis axis;
  axis.radius_m = 2.75;
  axis.taper = -0.55 / 98;
  const UnwrappedMesh unwrapped = UnwrapMesh(mesh, axis);
  const std::vector<double> radial(unwrapped.radial_m.begin(),
                                   unwrapped.radial_m.begin() + mesh.vertices.size());
  const std::vector<double> deviation = DeviationLayer(mesh, radial);
  std::vector<double> faces_before, faces_after, joints_after;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d p = mesh.vertices[i].cast<double>();
    if (p.z() < 0.3 || p.z() > 2.7) continue;  // away from the open ends
    const double depth = chimney.Surface(std::atan2(p.y(), p.x()), p.z()).depth_m;
    if (depth > 0) {
      joints_after.push_back(deviation[i]);
    } else {
      faces_before.push_back(std::abs(radial[i]));
      faces_after.push_back(std::abs(deviation[i]));
    }
  }
  const double before = Percentile(faces_before, 0.95), after = Percentile(faces_after, 0.95);
  const double joint = Percentile(joints_after, 0.5);
  std::printf(
      "deviation: brick faces |dev| p95 %.1f mm before, %.1f mm after; joints median %+.1f mm\n",
      1000 * before, 1000 * after, 1000 * joint);
  EXPECT_GT(before, 0.02);  // the ovality is there before ...
  EXPECT_LT(after, 0.004);  // ... and gone after
  EXPECT_GT(joint, 0.004);  // joints stand out as deeper (truth: 8 mm)
  EXPECT_LT(joint, 0.010);
}

TEST(Deviation, FalseColourHasALegendAndBlackHoles) {
  cv::Mat mm(100, 300, CV_32FC1);
  for (int u = 0; u < 300; ++u)
    mm.col(u).setTo(static_cast<float>(u / 10.0 - 15));  // -15 .. +15 mm
  mm.at<float>(50, 150) = std::numeric_limits<float>::quiet_NaN();
  const cv::Mat image = FalseColourDeviation(mm, 10);
  EXPECT_EQ(image.cols, 300);
  EXPECT_GT(image.rows, 100);  // the legend below
  EXPECT_EQ(image.at<cv::Vec3b>(50, 150), cv::Vec3b(0, 0, 0));
  // Saturated beyond the range, and the two ends differ.
  EXPECT_EQ(image.at<cv::Vec3b>(10, 0), image.at<cv::Vec3b>(10, 20));
  EXPECT_NE(image.at<cv::Vec3b>(10, 0), image.at<cv::Vec3b>(10, 299));
  EXPECT_THROW(FalseColourDeviation(cv::Mat(4, 4, CV_8UC1), 10), InputError);
}

TEST(Deviation, SizeMismatchIsAClearError) {
  io::Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}};
  EXPECT_THROW(DeviationLayer(mesh, {0.0, 1.0}), InputError);
}

}  // namespace
}  // namespace flue::recon
