#include "io/pose_file.h"

#include <gtest/gtest.h>

#include "io/error.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

using testing::TempDir;
using testing::WriteFile;

Trajectory Spiral() {
  std::vector<StampedPose> poses;
  for (int i = 0; i < 50; ++i) {
    StampedPose p;
    p.t_ns = 1403636580838555648LL + i * 5'000'123LL;
    p.world_from_body.linear() =
        Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d(0.1, 0.2, 1).normalized()).toRotationMatrix();
    p.world_from_body.translation() =
        Eigen::Vector3d(std::cos(0.1 * i), std::sin(0.1 * i), 0.01 * i);
    poses.push_back(p);
  }
  return Trajectory(poses);
}

void ExpectSame(const Trajectory& a, const Trajectory& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.poses()[i].t_ns, b.poses()[i].t_ns);
    EXPECT_TRUE(a.poses()[i].world_from_body.isApprox(b.poses()[i].world_from_body, 1e-12));
  }
}

TEST(PoseFile, EurocCsvRoundTrip) {
  TempDir dir;
  WriteEurocPoses(dir / "data.csv", Spiral());
  ExpectSame(Spiral(), ReadPoseFile(dir / "data.csv"));
}

TEST(PoseFile, TumRoundTripKeepsNanoseconds) {
  TempDir dir;
  WriteTumPoses(dir / "poses.tum", Spiral());
  ExpectSame(Spiral(), ReadPoseFile(dir / "poses.tum"));
}

TEST(PoseFile, TumOrderIsXyzw) {
  TempDir dir;
  // 90 degrees about z: q = (w, x, y, z) = (0.7071, 0, 0, 0.7071), TUM writes x y z w.
  WriteFile(dir / "t.txt", "# comment\n1.5 1 2 3 0 0 0.70710678118654752 0.70710678118654752\n");
  const Trajectory t = ReadPoseFile(dir / "t.txt");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t.poses()[0].t_ns, 1'500'000'000);
  EXPECT_TRUE((t.poses()[0].world_from_body.linear() * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(PoseFile, EurocGroundTruthWithExtraColumnsIsRead) {
  TempDir dir;
  WriteFile(
      dir / "data.csv",
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
      "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad "
      "s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y "
      "[m s^-2], b_a_RS_S_z [m s^-2]\n"
      "1403636580838555648,4.688319,-1.786938,0.783338,0.534108,-0.153029,-0.827383,-0.082152,"
      "-0.027876,0.033207,0.800006,-0.003172,0.021267,0.078502,-0.025266,0.136696,0.075593\n");
  const Trajectory t = ReadPoseFile(dir / "data.csv");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_NEAR(t.poses()[0].world_from_body.translation().x(), 4.688319, 1e-12);
}

// Each bad row is reported with its line and skipped; the good rows survive.
TEST(PoseFile, BadRowsAreReportedWithTheirLine) {
  TempDir dir;
  WriteFile(dir / "data.csv",
            "#timestamp,px,py,pz,qw,qx,qy,qz\n"
            "1000,0,0,0,1,0,0,0\n"
            "2000,0,0,nan,1,0,0,0\n"
            "3000,0,0,0,2,0,0,0\n"
            "2500,0,0,0,1,0,0,0\n"
            "4000,0,0\n"
            "abc,0,0,0,1,0,0,0\n"
            "5000,0,0,0,1,0,0,0\n");
  const PoseFileContents c = ReadPoseFileTolerant(dir / "data.csv", "poses.csv");
  EXPECT_EQ(c.trajectory.size(), 2u);
  std::vector<std::string> messages;
  for (const Problem& p : c.problems.items()) messages.push_back(p.ToString());
  ASSERT_EQ(messages.size(), 5u);
  EXPECT_EQ(messages[0], "poses.csv:3: position is not finite");
  EXPECT_EQ(messages[1],
            "poses.csv:4: quaternion norm 2 is not 1 (is the column order w, x, y, z?)");
  EXPECT_EQ(messages[2], "poses.csv:5: timestamp 2500 is not after the previous row (3000)");
  EXPECT_NE(messages[3].find("poses.csv:6: expected 8 fields"), std::string::npos);
  EXPECT_NE(messages[4].find("poses.csv:7: timestamp 'abc'"), std::string::npos);
  EXPECT_THROW(ReadPoseFile(dir / "data.csv"), InputError);
}

TEST(PoseFile, EmptyFileIsAnError) {
  TempDir dir;
  WriteFile(dir / "data.csv", "#timestamp,px,py,pz,qw,qx,qy,qz\n");
  const PoseFileContents c = ReadPoseFileTolerant(dir / "data.csv", "data.csv");
  ASSERT_EQ(c.problems.CountErrors(), 1u);
  EXPECT_EQ(c.problems.items()[0].ToString(), "data.csv: holds no poses");
}

TEST(PoseFile, UnreadableFileThrowsIoError) {
  EXPECT_THROW(ReadPoseFile("/nonexistent/poses.csv"), IoError);
}

}  // namespace
}  // namespace flue::io
