#include "fusion/pose_average.h"

#include "reconstruction/imu_preintegration.h"

namespace flue::fusion {

Eigen::Matrix3d AverageRotations(const std::vector<Eigen::Matrix3d>& rotations,
                                 const std::vector<double>& weights,
                                 const Eigen::Matrix3d& reference) {
  Eigen::Matrix3d mean = reference;
  for (int iteration = 0; iteration < 10; ++iteration) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double total = 0;
    for (std::size_t i = 0; i < rotations.size(); ++i) {
      sum += weights[i] * recon::LogSO3(mean.transpose() * rotations[i]);
      total += weights[i];
    }
    const Eigen::Vector3d step = sum / total;
    mean = mean * recon::ExpSO3(step);
    if (step.norm() < 1e-12) break;
  }
  return mean;
}

io::Trajectory VarianceWeightedAverage(const std::vector<PoseSource>& sources,
                                       const std::vector<SourceNoise>& noise,
                                       const std::vector<std::int64_t>& times_ns) {
  std::vector<std::int64_t> max_gap;
  max_gap.reserve(sources.size());
  for (const PoseSource& s : sources) max_gap.push_back(MaxGapNs(s.poses));
  std::vector<io::StampedPose> out;
  std::vector<Eigen::Matrix3d> rotations;
  std::vector<double> rotation_weights;
  for (const std::int64_t t : times_ns) {
    rotations.clear();
    rotation_weights.clear();
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    double position_weight = 0;
    std::size_t reference = 0;
    for (std::size_t i = 0; i < sources.size(); ++i) {
      const auto pose = SourcePoseAt(sources[i].poses, t, max_gap[i]);
      if (!pose) continue;
      const double wp = 1 / (noise[i].position_m * noise[i].position_m);
      const double wr = 1 / (noise[i].rotation_rad * noise[i].rotation_rad);
      position += wp * pose->translation();
      position_weight += wp;
      // The reference is the most certain rotation, so the mean starts near it.
      if (rotations.empty() || wr > rotation_weights[reference]) reference = rotations.size();
      rotations.push_back(pose->linear());
      rotation_weights.push_back(wr);
    }
    if (rotations.empty()) continue;
    io::StampedPose pose;
    pose.t_ns = t;
    pose.world_from_body.translation() = position / position_weight;
    pose.world_from_body.linear() =
        AverageRotations(rotations, rotation_weights, rotations[reference]);
    out.push_back(pose);
  }
  return io::Trajectory(std::move(out));
}

}  // namespace flue::fusion
