#include "io/stereo_rig.h"

#include <random>

#include <gtest/gtest.h>

#include "io/error.h"

namespace flue::io {
namespace {

Camera TestCamera(double k1) {
  return Camera(640, 400, {420, 421, 322, 198}, DistortionModel::kRadTan, {k1, 0.02, 1e-4, -2e-4});
}

// flue's rig: cameras stacked vertically, each turned 90 degrees about its optical
// axis, so the baseline lies along image x; a small misalignment on top.
StereoRig VerticalRig() {
  Eigen::Isometry3d cam1_from_cam0 = Eigen::Isometry3d::Identity();
  cam1_from_cam0.linear() = (Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(-0.015, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  cam1_from_cam0.translation() = -cam1_from_cam0.linear() * Eigen::Vector3d(0.25, 0.004, -0.003);
  return {TestCamera(-0.1), TestCamera(-0.09), cam1_from_cam0};
}

// The same rig with the cameras upright: baseline along image y.
StereoRig UprightRig() {
  StereoRig rig = VerticalRig();
  rig.cam1_from_cam0.translation() =
      -rig.cam1_from_cam0.linear() * Eigen::Vector3d(-0.004, 0.25, 0.003);
  return rig;
}

// Projects random points in front of both cameras into the rectified images and
// returns the largest difference across the axis that must agree.
double WorstMisalignmentPx(const StereoRig& rig, const StereoRectification& rect) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lateral(-1.0, 1.0), depth(1.0, 4.0);
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p0(lateral(rng), lateral(rng), depth(rng));
    const Eigen::Vector3d p1 = rig.cam1_from_cam0 * p0;
    const auto a = rect.rectified.Project(rect.rect0_from_cam0 * p0);
    const auto b = rect.rectified.Project(rect.rect1_from_cam1 * p1);
    if (!a || !b) continue;
    const int axis = rect.axis == DisparityAxis::kRows ? 1 : 0;
    worst = std::max(worst, std::abs((*a)[axis] - (*b)[axis]));
  }
  return worst;
}

TEST(StereoRig, VerticalRigTurnedNinetyDegreesRectifiesToRows) {
  const StereoRig rig = VerticalRig();
  const StereoRectification rect = RectifyStereo(rig, {.compute_maps = false});
  EXPECT_EQ(rect.axis, DisparityAxis::kRows);
  EXPECT_LT(WorstMisalignmentPx(rig, rect), 1e-9);
  EXPECT_NEAR(rect.cam1_in_rect0.x(), rig.BaselineM(), 1e-12);
  EXPECT_NEAR(rect.cam1_in_rect0.tail<2>().norm(), 0, 1e-12);
}

TEST(StereoRig, UprightRigRectifiesToColumns) {
  const StereoRig rig = UprightRig();
  const StereoRectification rect = RectifyStereo(rig, {.compute_maps = false});
  EXPECT_EQ(rect.axis, DisparityAxis::kColumns);
  EXPECT_LT(WorstMisalignmentPx(rig, rect), 1e-9);
  EXPECT_NEAR(rect.cam1_in_rect0.y(), rig.BaselineM(), 1e-12);
}

TEST(StereoRig, AxisCanBeForced) {
  const StereoRig rig = VerticalRig();
  const StereoRectification rect =
      RectifyStereo(rig, {.axis = DisparityAxis::kColumns, .compute_maps = false});
  EXPECT_EQ(rect.axis, DisparityAxis::kColumns);
  EXPECT_LT(WorstMisalignmentPx(rig, rect), 1e-9);
}

TEST(StereoRig, RemapTablesPointAtTheSourcePixel) {
  const StereoRig rig = VerticalRig();
  const StereoRectification rect = RectifyStereo(rig);
  ASSERT_EQ(rect.maps1.map_x.cols, 640);
  for (int v = 50; v < 400; v += 97) {
    for (int u = 40; u < 640; u += 131) {
      const Eigen::Vector3d ray =
          rect.rect1_from_cam1.transpose() * rect.rectified.Unproject(Eigen::Vector2d(u, v));
      const auto source = rig.cam1.Project(ray);
      ASSERT_TRUE(source);
      EXPECT_NEAR(rect.maps1.map_x.at<float>(v, u), source->x(), 1e-3);
      EXPECT_NEAR(rect.maps1.map_y.at<float>(v, u), source->y(), 1e-3);
    }
  }
  // `shows` marks the pixels whose source lies in the camera: in a grown
  // rectification, not the fill beyond the distorted border.
  const StereoRectification grown = RectifyStereo(rig, {.cover_input = true});
  int fill = 0;
  for (int v = 0; v < grown.rectified.height(); ++v)
    for (int u = 0; u < grown.rectified.width(); ++u) {
      const float x = grown.maps0.map_x.at<float>(v, u), y = grown.maps0.map_y.at<float>(v, u);
      const bool inside = x >= -0.5f && x <= 639.5f && y >= -0.5f && y <= 399.5f;
      ASSERT_EQ(grown.maps0.shows.at<std::uint8_t>(v, u), inside ? 255 : 0) << u << " " << v;
      fill += inside ? 0 : 1;
    }
  EXPECT_GT(fill, 1000);
  EXPECT_EQ(
      grown.maps0.shows.at<std::uint8_t>(grown.rectified.height() / 2, grown.rectified.width() / 2),
      255);
}

// Every pixel of both inputs, border included, lands inside the grown
// rectified images; without the option the distorted border does not.
TEST(StereoRig, CoverInputKeepsEveryInputPixel) {
  const StereoRig rig = VerticalRig();
  const auto outside = [&](const StereoRectification& rect) {
    int n = 0;
    for (const auto& [camera, rect_from_cam] :
         {std::pair{&rig.cam0, rect.rect0_from_cam0}, std::pair{&rig.cam1, rect.rect1_from_cam1}})
      for (int v = 0; v < camera->height(); ++v)
        for (int u = 0; u < camera->width(); u += (v == 0 || v == camera->height() - 1) ? 1 : 639) {
          const auto p = rect.rectified.Project(rect_from_cam * camera->Unproject({u, v}));
          n += p && rect.rectified.Contains(*p) ? 0 : 1;
        }
    return n;
  };
  const StereoRectification plain = RectifyStereo(rig, {.compute_maps = false});
  const StereoRectification grown =
      RectifyStereo(rig, {.cover_input = true, .compute_maps = false});
  EXPECT_GT(outside(plain), 100);
  EXPECT_EQ(outside(grown), 0);
  EXPECT_EQ(grown.rectified.intrinsics().fx, plain.rectified.intrinsics().fx);
  EXPECT_GT(grown.rectified.width(), 640);
  EXPECT_LT(grown.rectified.width(), 800);  // grown by the border, not more
  EXPECT_NEAR(grown.rectified.intrinsics().cx, (grown.rectified.width() - 1) / 2.0, 1e-12);
  // The plain image is the grown one's centre, at whole pixels: a pixel of the
  // plain image and the same pixel of the core look along one ray.
  EXPECT_EQ(plain.core, cv::Rect(0, 0, 640, 400));
  EXPECT_EQ(grown.core.size(), plain.core.size());
  EXPECT_EQ(grown.core.x, (grown.rectified.width() - 640) / 2);
  EXPECT_EQ(grown.core.y, (grown.rectified.height() - 400) / 2);
  for (const Eigen::Vector2d& plain_px : {Eigen::Vector2d(0, 0), Eigen::Vector2d(639, 399)}) {
    const Eigen::Vector2d grown_px = plain_px + Eigen::Vector2d(grown.core.x, grown.core.y);
    EXPECT_LT((plain.rectified.Unproject(plain_px) - grown.rectified.Unproject(grown_px)).norm(),
              1e-12);
  }
}

// A fisheye's border rays lie near 90 degrees, far out in a pinhole image:
// growing stops at max_growth, evenly, with the plain image still centred.
TEST(StereoRig, CoverInputOfAFisheyeStopsAtItsLimit) {
  StereoRig rig = VerticalRig();
  for (Camera* camera : {&rig.cam0, &rig.cam1})
    *camera =
        Camera(640, 400, {200, 200, 320, 200}, DistortionModel::kEquidistant, {0.05, -0.01, 0, 0});
  const StereoRectification grown =
      RectifyStereo(rig, {.cover_input = true, .compute_maps = false});
  EXPECT_LE(grown.rectified.width(), 960);
  EXPECT_LE(grown.rectified.height(), 600);
  EXPECT_GT(grown.rectified.width(), 900);  // it did want more
  EXPECT_EQ((grown.rectified.width() - 640) % 2, 0);
  EXPECT_EQ((grown.rectified.height() - 400) % 2, 0);
  EXPECT_EQ(grown.core, cv::Rect((grown.rectified.width() - 640) / 2,
                                 (grown.rectified.height() - 400) / 2, 640, 400));
  EXPECT_THROW(RectifyStereo(rig, {.cover_input = true, .max_growth = 0.5}), InputError);
}

TEST(StereoRig, ZeroBaselineIsRejected) {
  StereoRig rig = VerticalRig();
  rig.cam1_from_cam0.translation().setZero();
  EXPECT_THROW(RectifyStereo(rig), InputError);
}

}  // namespace
}  // namespace flue::io
