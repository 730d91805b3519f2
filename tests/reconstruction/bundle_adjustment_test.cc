#include "reconstruction/bundle_adjustment.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "io/error.h"

namespace flue::recon {
namespace {

// A camera on a small circle looking outward at a cylinder wall, as in a chimney.
Eigen::Isometry3d WorldFromCam0(double angle, double z) {
  const Eigen::Vector3d out(std::cos(angle), std::sin(angle), 0);
  Eigen::Matrix3d r;
  r.col(2) = out;                        // optical axis to the wall
  r.col(1) = Eigen::Vector3d(0, 0, -1);  // image y down the chimney
  r.col(0) = r.col(1).cross(r.col(2));
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = 0.3 * out + Eigen::Vector3d(0, 0, z);
  return t;
}

io::StereoRig Rig() {
  const io::Camera cam0(640, 400, {383, 383, 320, 200}, io::DistortionModel::kRadTan,
                        {-0.12, 0.045, 2e-4, -1e-4});
  const io::Camera cam1(640, 400, {385, 385, 318, 201}, io::DistortionModel::kRadTan,
                        {-0.11, 0.045, -2e-4, -1e-4});
  Eigen::Isometry3d cam1_from_cam0 = Eigen::Isometry3d::Identity();
  cam1_from_cam0.translation() = Eigen::Vector3d(-0.2, 0, 0);
  return {cam0, cam1, cam1_from_cam0};
}

struct Scene {
  int reach = 100;         // a point is seen in this many following keyframes
  double pixel_noise = 0;  // px, on every observation but the source's cam0
  bool refine_intrinsics = true;
  int points_per_keyframe = 150;
  double calibration_fx_error = 0;  // px, of the cam0 focal length the adjustment starts from
};

// Keyframes looking at wall points (radius 1.8 m), priors off by centimetres
// and a degree. Returns the worst pose error after adjustment, metres.
double Adjust(const Scene& scene, BundleSummary* summary, io::StereoRig* refined) {
  const io::StereoRig rig = Rig();
  std::mt19937 random(5);
  std::normal_distribution<double> noise(0, 1);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Keyframe> keyframes;
  std::vector<Eigen::Isometry3d> truth;
  const int n = 12;
  for (int k = 0; k < n; ++k) {
    truth.push_back(WorldFromCam0(0.15 * k, 0.05 * k));
    Keyframe kf;
    Eigen::Isometry3d prior = truth.back();
    prior.translation() += 0.02 * Eigen::Vector3d(noise(random), noise(random), noise(random));
    prior.linear() =
        prior.linear() *
        Eigen::AngleAxisd(0.017 * noise(random), Eigen::Vector3d::UnitY()).toRotationMatrix();
    kf.world_from_cam0 = kf.prior_world_from_cam0 = k == 0 ? truth.back() : prior;
    keyframes.push_back(kf);
  }
  // Wall points (radius 1.8) seen by each keyframe's cam0 and cam1.
  TrackSet tracks;
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < scene.points_per_keyframe; ++i) {
      const double angle = 0.15 * k + (unit(random) - 0.5) * 0.9;
      const double z = 0.05 * k + (unit(random) - 0.5) * 1.2;
      const Eigen::Vector3d world(1.8 * std::cos(angle), 1.8 * std::sin(angle), z);
      const Eigen::Vector3d in_cam0 = truth[static_cast<std::size_t>(k)].inverse() * world;
      const auto p0 = rig.cam0.Project(in_cam0),
                 p1 = rig.cam1.Project(rig.cam1_from_cam0 * in_cam0);
      if (!p0 || !p1 || !rig.cam0.Contains(*p0) || !rig.cam1.Contains(*p1)) continue;
      StereoFeatures& f = keyframes[static_cast<std::size_t>(k)].features;
      f.pixel0.push_back(*p0);
      f.pixel1.push_back(*p1 + scene.pixel_noise * Eigen::Vector2d(noise(random), noise(random)));
      f.point_cam0.push_back(in_cam0 * (1 + 0.005 * noise(random)));  // stereo depth error
      Track t{k, static_cast<int>(f.size() - 1), {{k, 0, *p0}, {k, 1, f.pixel1.back()}}};
      for (int b = k + 1; b < n && b <= k + scene.reach; ++b) {
        const Eigen::Vector3d in_b = truth[static_cast<std::size_t>(b)].inverse() * world;
        const auto pb = rig.cam0.Project(in_b);
        if (in_b.z() > 0 && pb && rig.cam0.Contains(*pb))
          t.observations.push_back(
              {b, 0, *pb + scene.pixel_noise * Eigen::Vector2d(noise(random), noise(random))});
      }
      if (t.observations.size() > 2) tracks.tracks.push_back(t);
    }
  }
  *refined = rig;
  if (scene.calibration_fx_error != 0) {
    const io::PinholeIntrinsics k = rig.cam0.intrinsics();
    refined->cam0 = io::Camera(rig.cam0.width(), rig.cam0.height(),
                               {k.fx + scene.calibration_fx_error, k.fy, k.cx, k.cy},
                               rig.cam0.model(), rig.cam0.coeffs());
  }
  std::vector<Eigen::Vector3d> points;
  BundleOptions o;
  o.prior_translation_m = 0;  // vision alone
  o.refine_intrinsics = scene.refine_intrinsics;
  *summary = AdjustBundle(keyframes, tracks, *refined, points, o);
  double worst = 0;
  for (int k = 0; k < n; ++k)
    worst = std::max(worst, (keyframes[static_cast<std::size_t>(k)].world_from_cam0.translation() -
                             truth[static_cast<std::size_t>(k)].translation())
                                .norm());
  return worst;
}

TEST(BundleAdjustment, RecoversTruePosesAndIntrinsicsFromExactObservations) {
  BundleSummary s;
  io::StereoRig refined = Rig();
  const double worst = Adjust({}, &s, &refined);
  std::printf("bundle, exact: rms %.3f -> %.4f px, worst pose error %.3f mm, fx %.3f\n",
              s.passes[0].initial_rms_px, s.passes.back().final_rms_px, 1000 * worst,
              refined.cam0.intrinsics().fx);
  EXPECT_LT(worst, 0.0005);
  EXPECT_LT(s.passes.back().final_rms_px, 0.01);
  EXPECT_NEAR(refined.cam0.intrinsics().fx, 383, 0.1);
}

// As the fast map sees it: each point in its own stereo pair and the next two
// keyframes' cam0, 0.3 px noise.
TEST(BundleAdjustment, ShortTracksWithNoiseStayWithinMillimetres) {
  BundleSummary s;
  io::StereoRig refined = Rig();
  Scene scene;
  scene.reach = 2;
  scene.pixel_noise = 0.3;
  scene.refine_intrinsics = false;
  const double worst = Adjust(scene, &s, &refined);
  std::printf("bundle, short noisy tracks: worst pose error %.2f mm\n", 1000 * worst);
  EXPECT_LT(worst, 0.01);
}

// The intrinsics pass is tried on a quarter of the tracks first (here 9,600
// tracks, so the trial has 2,400): a calibration that is right is left alone
// after the trial alone; one that is off by 1 % gains in the trial, and the
// full pass then recovers it.
TEST(BundleAdjustment, TheIntrinsicsTrialDecidesWhetherTheFullPassRuns) {
  Scene scene;
  scene.points_per_keyframe = 800;
  scene.pixel_noise = 0.3;
  BundleSummary right;
  io::StereoRig refined = Rig();
  Adjust(scene, &right, &refined);
  ASSERT_EQ(right.passes.size(), 3u);
  EXPECT_EQ(right.passes[2].name, "intrinsics (trial on 1/4 of the tracks)");
  EXPECT_FALSE(right.passes[2].accepted);
  EXPECT_FALSE(right.intrinsics_refined);
  EXPECT_EQ(refined.cam0.intrinsics().fx, 383);  // untouched

  scene.calibration_fx_error = 3.8;
  BundleSummary off;
  refined = Rig();
  const double worst = Adjust(scene, &off, &refined);
  std::printf("bundle, fx off by 3.8 px: passes");
  for (const BundlePass& p : off.passes)
    std::printf(" [%s: %.3f -> %.3f px, %.2f s%s]", p.name.c_str(), p.initial_rms_px,
                p.final_rms_px, p.seconds, p.accepted ? "" : ", undone");
  std::printf("; fx %.2f, worst pose error %.2f mm\n", refined.cam0.intrinsics().fx,
              1000 * worst);
  ASSERT_EQ(off.passes.size(), 4u);
  EXPECT_TRUE(off.passes[2].accepted);  // the trial gained ...
  EXPECT_EQ(off.passes[3].name, "intrinsics");
  EXPECT_TRUE(off.passes[3].accepted);  // ... and the full pass is kept
  EXPECT_TRUE(off.intrinsics_refined);
  EXPECT_NEAR(refined.cam0.intrinsics().fx, 383, 0.5);
  EXPECT_LT(worst, 0.005);
}

TEST(BundleAdjustment, NothingToAdjustIsAClearError) {
  std::vector<Keyframe> keyframes(1);
  io::StereoRig rig = Rig();
  std::vector<Eigen::Vector3d> points;
  EXPECT_THROW(AdjustBundle(keyframes, {}, rig, points, {}), InputError);
}

}  // namespace
}  // namespace flue::recon
