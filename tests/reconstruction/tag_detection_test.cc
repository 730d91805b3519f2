// tag36h11 detection on a rendered floor: corners against the projection of the
// true corners (tags.json's convention, io/tag_corners.h), in flue's pixel convention.

#include "reconstruction/tag_detection.h"

#include <cmath>
#include <iostream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "io/error.h"
#include "simulation/chimney_defects.h"
#include "simulation/chimney_presets.h"
#include "simulation/floor_tags.h"
#include "simulation/rig.h"

namespace flue::recon {
namespace {

struct CornerErrors {
  int tags = 0;
  double max_px = 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
};

CornerErrors Detected(bool noise, double height_m) {
  const sim::ChimneyParams params = sim::PresetParams("mockup");
  const sim::Chimney chimney(params, sim::GenerateDefects(params, 0, 1));
  const sim::FloorTagOptions options;
  const std::vector<sim::FloorTag> tags = sim::LayFloorTags(chimney, options, 7);
  const auto rig = sim::SimulatedRig({});
  const io::CameraCalibration cam = sim::DownCamera(options, 10, rig.back());
  const sim::FloorRenderer renderer(chimney, tags, cam.camera, options.supersample);
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
  world_from_body.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  world_from_body.translation() = Eigen::Vector3d(0.13, -0.07, height_m);
  const Eigen::Isometry3d world_from_cam = world_from_body * cam.cam_from_body.inverse();
  const cv::Mat image = renderer.Render(world_from_cam, noise, 11);
  const TagDetector detector;
  CornerErrors e;
  for (const TagDetection& d : detector.Detect(image)) {
    EXPECT_LT(d.id, static_cast<int>(tags.size()));
    if (d.id >= static_cast<int>(tags.size())) continue;
    ++e.tags;
    for (int k = 0; k < 4; ++k) {
      const auto truth =
          cam.camera.Project(world_from_cam.inverse() * tags[d.id].corners_in_world[k]);
      EXPECT_TRUE(truth.has_value());
      const Eigen::Vector2d err = d.corners[k] - *truth;
      e.max_px = std::max(e.max_px, err.norm());
      e.mean += err;
    }
  }
  if (e.tags > 0) e.mean /= 4.0 * e.tags;
  std::cout << (noise ? "noisy" : "noise-free") << " at " << height_m << " m: " << e.tags
            << " tags, corner error max " << e.max_px << " px, mean (" << e.mean.x() << ", "
            << e.mean.y() << ") px\n";
  return e;
}

// Metric: the distance of each detected corner from the true corner projected through
// the lens model, pixels; the mean error vector shows a convention offset (apriltag's
// half-pixel).
TEST(TagDetection, CornersLandOnTheProjectedTrueCorners) {
  const CornerErrors clean = Detected(false, 1.0);
  EXPECT_GE(clean.tags, 3);
  EXPECT_LT(clean.max_px, 0.35);
  EXPECT_LT(clean.mean.norm(), 0.08);
  const CornerErrors noisy = Detected(true, 1.0);
  EXPECT_GE(noisy.tags, 3);
  EXPECT_LT(noisy.max_px, 0.45);
}

TEST(TagDetection, NothingInAnImageWithoutTags) {
  cv::Mat grey(480, 752, CV_8UC1);
  cv::randu(grey, 40, 90);
  EXPECT_TRUE(TagDetector().Detect(grey).empty());
}

TEST(TagDetection, BadOptionsAreRefused) {
  TagDetectorOptions o;
  o.max_hamming = 3;
  EXPECT_FALSE(o.Check().empty());
  EXPECT_THROW(TagDetector{o}, flue::InputError);
}

}  // namespace
}  // namespace flue::recon
