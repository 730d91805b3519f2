#include "io/camera.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "io/error.h"

namespace flue::io {
namespace {

Camera RadTanCamera() {
  return Camera(752, 480, {458.654, 457.296, 367.215, 248.375}, DistortionModel::kRadTan,
                {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
}

Camera EquidistantCamera() {
  return Camera(640, 512, {190.97, 190.97, 254.93, 256.90}, DistortionModel::kEquidistant,
                {0.0034823894, 0.0007150348, -0.0020532361, 0.0002029367});
}

std::vector<cv::Point3d> SamplePoints() {
  std::vector<cv::Point3d> points;
  for (double x = -0.5; x <= 0.5; x += 0.1) {
    for (double y = -0.4; y <= 0.4; y += 0.1) points.emplace_back(x, y, 1.0 + 0.3 * x);
  }
  return points;
}

// The projection must agree with OpenCV's, the reference implementation of
// both Kalibr models.
TEST(Camera, RadTanProjectionMatchesOpenCv) {
  const Camera camera = RadTanCamera();
  const auto points = SamplePoints();
  cv::Mat k;
  cv::eigen2cv(camera.K(), k);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, camera.coeffs(), expected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto pixel = camera.Project({points[i].x, points[i].y, points[i].z});
    ASSERT_TRUE(pixel);
    EXPECT_NEAR(pixel->x(), expected[i].x, 1e-9);
    EXPECT_NEAR(pixel->y(), expected[i].y, 1e-9);
  }
}

TEST(Camera, EquidistantProjectionMatchesOpenCvFisheye) {
  const Camera camera = EquidistantCamera();
  const auto points = SamplePoints();
  cv::Mat k;
  cv::eigen2cv(camera.K(), k);
  std::vector<cv::Point2d> expected;
  cv::fisheye::projectPoints(points, expected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k,
                             camera.coeffs());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto pixel = camera.Project({points[i].x, points[i].y, points[i].z});
    ASSERT_TRUE(pixel);
    EXPECT_NEAR(pixel->x(), expected[i].x, 1e-6);
    EXPECT_NEAR(pixel->y(), expected[i].y, 1e-6);
  }
}

TEST(Camera, UnprojectInvertsProjectOverTheImage) {
  for (const Camera& camera : {RadTanCamera(), EquidistantCamera()}) {
    double worst = 0;
    for (int v = 0; v < camera.height(); v += 16) {
      for (int u = 0; u < camera.width(); u += 16) {
        const Eigen::Vector2d pixel(u, v);
        const auto back = camera.Project(camera.Unproject(pixel) * 2.5);
        ASSERT_TRUE(back);
        worst = std::max(worst, (*back - pixel).norm());
      }
    }
    EXPECT_LT(worst, 1e-8) << KalibrName(camera.model());
  }
}

TEST(Camera, PointBehindCameraDoesNotProject) {
  EXPECT_FALSE(RadTanCamera().Project({0.1, 0.1, -1.0}));
  EXPECT_FALSE(RadTanCamera().Project({0.1, 0.1, 0.0}));
}

TEST(Camera, RejectsBadParametersWithReason) {
  EXPECT_THROW(Camera(640, 480, {0, 400, 320, 240}), InputError);
  EXPECT_THROW(Camera(0, 480, {400, 400, 320, 240}), InputError);
  try {
    Camera(640, 480, {400, 400, 320, 240}, DistortionModel::kRadTan, {0.1, 0.2});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("takes 4 coefficients, got 2"), std::string::npos);
  }
}

TEST(Camera, UndistortMapsMatchOpenCv) {
  const Camera camera = RadTanCamera();
  const Camera target(752, 480, {400, 400, 375.5, 239.5});
  const RemapTables ours = UndistortRectifyMaps(camera, Eigen::Matrix3d::Identity(), target);
  cv::Mat k, k_new, map_x, map_y;
  cv::eigen2cv(camera.K(), k);
  cv::eigen2cv(target.K(), k_new);
  cv::initUndistortRectifyMap(k, camera.coeffs(), cv::Mat(), k_new, cv::Size(752, 480), CV_32FC1,
                              map_x, map_y);
  double worst = 0;
  for (int v = 0; v < 480; v += 7) {
    for (int u = 0; u < 752; u += 7) {
      worst = std::max<double>(worst, std::abs(ours.map_x.at<float>(v, u) - map_x.at<float>(v, u)));
      worst = std::max<double>(worst, std::abs(ours.map_y.at<float>(v, u) - map_y.at<float>(v, u)));
    }
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(Camera, DistortionModelNames) {
  EXPECT_EQ(ParseDistortionModel("radtan"), DistortionModel::kRadTan);
  EXPECT_EQ(ParseDistortionModel("radial-tangential"), DistortionModel::kRadTan);
  EXPECT_EQ(ParseDistortionModel("equidistant"), DistortionModel::kEquidistant);
  EXPECT_FALSE(ParseDistortionModel("fov"));
}

}  // namespace
}  // namespace flue::io
