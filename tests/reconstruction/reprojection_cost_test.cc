#include "reconstruction/reprojection_cost.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace flue::recon {
namespace {

// Each analytic partial against a central difference of the residual in that
// parameter (the quaternion's four ambient coordinates included).
void ExpectDerivativesMatchDifferences(const ReprojectionCost& cost, std::vector<double*> blocks,
                                       const std::string& what) {
  const auto& sizes = cost.parameter_block_sizes();
  double residual[2];
  std::vector<std::vector<double>> jacobian(sizes.size());
  std::vector<double*> jacobian_ptrs;
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    jacobian[b].resize(2 * static_cast<std::size_t>(sizes[b]));
    jacobian_ptrs.push_back(jacobian[b].data());
  }
  ASSERT_TRUE(cost.Evaluate(blocks.data(), residual, jacobian_ptrs.data())) << what;
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    for (int i = 0; i < sizes[b]; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(blocks[b][i])), kept = blocks[b][i];
      double plus[2], minus[2];
      blocks[b][i] = kept + h;
      ASSERT_TRUE(cost.Evaluate(blocks.data(), plus, nullptr));
      blocks[b][i] = kept - h;
      ASSERT_TRUE(cost.Evaluate(blocks.data(), minus, nullptr));
      blocks[b][i] = kept;
      for (int r = 0; r < 2; ++r) {
        const double numeric = (plus[r] - minus[r]) / (2 * h);
        const double analytic = jacobian[b][static_cast<std::size_t>(r * sizes[b] + i)];
        EXPECT_NEAR(analytic, numeric, 1e-4 + 1e-6 * std::abs(numeric))
            << what << ": block " << b << ", parameter " << i << ", residual " << r;
      }
    }
  }
}

// For each pass's blocks and each distortion model, in cam0 and in a rotated
// cam1, at a pose a few degrees off and a point near the image corner (where
// the distortion is strongest).
TEST(ReprojectionCost, AnalyticDerivativesMatchCentralDifferences) {
  const Eigen::Quaterniond rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, -0.4).normalized()));
  Eigen::Vector3d translation(0.1, -0.3, 0.2);
  Eigen::Vector3d point = rotation.conjugate() * (Eigen::Vector3d(0.9, 0.5, 1.5) - translation);
  Eigen::Isometry3d cam1_from_cam0 = Eigen::Isometry3d::Identity();
  cam1_from_cam0.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  cam1_from_cam0.translation() = Eigen::Vector3d(-0.2, 0.001, 0.002);
  struct Model {
    io::DistortionModel model;
    ReprojectionCost::Intrinsics intrinsics;
  };
  const std::vector<Model> models = {
      {io::DistortionModel::kRadTan, {575, 577, 483, 297, -0.12, 0.045, 2e-4, -1e-4}},
      {io::DistortionModel::kEquidistant, {575, 577, 483, 297, 0.05, -0.01, 0.003, -0.001}},
      {io::DistortionModel::kNone, {575, 577, 483, 297, 0, 0, 0, 0}}};
  for (const Model& m : models) {
    ReprojectionCost::Intrinsics k = m.intrinsics;
    for (const auto moves : {ReprojectionCost::Moves::kPoint, ReprojectionCost::Moves::kPosePoint,
                             ReprojectionCost::Moves::kAll}) {
      for (const Eigen::Isometry3d& cam_from_cam0 :
           {Eigen::Isometry3d::Identity(), cam1_from_cam0}) {
        const ReprojectionCost cost(moves, {900, 560}, m.model, cam_from_cam0, k, rotation,
                                    translation);
        Eigen::Quaterniond q = rotation;
        std::vector<double*> blocks;
        if (moves != ReprojectionCost::Moves::kPoint)
          blocks = {q.coeffs().data(), translation.data()};
        blocks.push_back(point.data());
        if (moves == ReprojectionCost::Moves::kAll) blocks.push_back(k.data());
        ExpectDerivativesMatchDifferences(cost, blocks,
                                          "model " + std::to_string(static_cast<int>(m.model)) +
                                              ", moves " + std::to_string(static_cast<int>(moves)));
      }
    }
  }
}

// The residual the pass "points" sees is the one "poses and points" sees with the
// same pose: the held pose is used as given.
TEST(ReprojectionCost, AHeldPoseGivesTheSameResidualAsAMovingOne) {
  const Eigen::Quaterniond rotation(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d translation(0.05, 0.1, -0.2), point(0.3, -0.2, 1.8);
  const ReprojectionCost::Intrinsics k = {575, 577, 483, 297, -0.12, 0.045, 2e-4, -1e-4};
  const ReprojectionCost held(ReprojectionCost::Moves::kPoint, {100, 200},
                              io::DistortionModel::kRadTan, Eigen::Isometry3d::Identity(), k,
                              rotation, translation);
  const ReprojectionCost moving(ReprojectionCost::Moves::kPosePoint, {100, 200},
                                io::DistortionModel::kRadTan, Eigen::Isometry3d::Identity(), k);
  const double* held_blocks[] = {point.data()};
  const double* moving_blocks[] = {rotation.coeffs().data(), translation.data(), point.data()};
  double a[2], b[2];
  ASSERT_TRUE(held.Evaluate(held_blocks, a, nullptr));
  ASSERT_TRUE(moving.Evaluate(moving_blocks, b, nullptr));
  EXPECT_DOUBLE_EQ(a[0], b[0]);
  EXPECT_DOUBLE_EQ(a[1], b[1]);
}

TEST(ReprojectionCost, APointBehindTheCameraIsNoResidual) {
  const ReprojectionCost cost(ReprojectionCost::Moves::kPoint, {0, 0}, io::DistortionModel::kNone,
                              Eigen::Isometry3d::Identity(), {500, 500, 320, 200, 0, 0, 0, 0});
  const Eigen::Vector3d behind(0, 0, -1);
  const double* parameters[] = {behind.data()};
  double residuals[2];
  EXPECT_FALSE(cost.Evaluate(parameters, residuals, nullptr));
}

}  // namespace
}  // namespace flue::recon
