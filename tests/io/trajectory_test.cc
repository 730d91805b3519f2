#include "io/trajectory.h"

#include <gtest/gtest.h>

#include "io/error.h"

namespace flue::io {
namespace {

StampedPose PoseAt(std::int64_t t_ns, double yaw, const Eigen::Vector3d& p) {
  StampedPose pose;
  pose.t_ns = t_ns;
  pose.world_from_body.linear() =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.world_from_body.translation() = p;
  return pose;
}

Trajectory ThreePoses() {
  return Trajectory(
      {PoseAt(1000, 0.0, {0, 0, 0}), PoseAt(2000, 1.0, {1, 2, 3}), PoseAt(10000, 1.2, {2, 2, 3})});
}

TEST(Trajectory, InterpolatesLinearlyAndBySlerp) {
  const PoseSample s = ThreePoses().At(1250, 5000);
  ASSERT_EQ(s.status, PoseLookup::kOk);
  EXPECT_TRUE(s.world_from_body.translation().isApprox(Eigen::Vector3d(0.25, 0.5, 0.75)));
  const Eigen::AngleAxisd rotation(s.world_from_body.linear());
  EXPECT_NEAR(rotation.angle(), 0.25, 1e-12);
  EXPECT_NEAR(rotation.axis().z(), 1.0, 1e-12);
}

TEST(Trajectory, ExactTimesGiveTheStoredPose) {
  const PoseSample s = ThreePoses().At(2000, 1);
  ASSERT_EQ(s.status, PoseLookup::kOk);
  EXPECT_TRUE(s.world_from_body.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(Trajectory, RefusesToExtrapolate) {
  EXPECT_EQ(ThreePoses().At(999, 5000).status, PoseLookup::kBeforeStart);
  EXPECT_EQ(ThreePoses().At(10001, 5000).status, PoseLookup::kAfterEnd);
  EXPECT_EQ(Trajectory().At(0, 5000).status, PoseLookup::kEmpty);
}

TEST(Trajectory, ReportsGaps) {
  const Trajectory t = ThreePoses();
  const PoseSample s = t.At(5000, 5000);
  EXPECT_EQ(s.status, PoseLookup::kInGap);
  EXPECT_EQ(s.gap_ns, 8000);
  const auto gaps = t.Gaps(5000);
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_EQ(gaps[0].from_ns, 2000);
  EXPECT_EQ(gaps[0].to_ns, 10000);
  EXPECT_EQ(t.At(5000, 8000).status, PoseLookup::kOk);
}

TEST(Trajectory, RejectsNonIncreasingTimes) {
  EXPECT_THROW(Trajectory({PoseAt(2000, 0, {0, 0, 0}), PoseAt(2000, 0, {0, 0, 0})}), InputError);
  EXPECT_THROW(Trajectory({PoseAt(2000, 0, {0, 0, 0}), PoseAt(1000, 0, {0, 0, 0})}), InputError);
}

TEST(Trajectory, SlerpTakesTheShortWay) {
  // Yaw from +170 to -170 degrees: the midpoint is 180, not 0.
  const Eigen::Isometry3d mid =
      Interpolate(PoseAt(0, 170 * M_PI / 180, {0, 0, 0}).world_from_body,
                  PoseAt(1, -170 * M_PI / 180, {0, 0, 0}).world_from_body, 0.5);
  EXPECT_NEAR(Eigen::AngleAxisd(mid.linear()).angle(), M_PI, 1e-9);
}

}  // namespace
}  // namespace flue::io
