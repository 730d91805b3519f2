#pragma once

// Averages of poses: the Lie-algebra rotation average (Govindu, "Lie-algebraic
// averaging for globally consistent motion estimation", CVPR 2004: the weighted mean
// of the rotations' logarithms around a reference, iterated with the reference moved
// to the mean) and the pose-fusion paper's variance-weighted average, eq. (11):
//   x = sum(x_i / s_i^2) / sum(1 / s_i^2),
// positions in R^3 and rotations on the manifold by the former.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "fusion/pose_source.h"

namespace flue::fusion {

// Weighted so(3) mean of `rotations` starting at `reference`; weights > 0. Converges
// in a few iterations for rotations within ~90 deg of each other.
Eigen::Matrix3d AverageRotations(const std::vector<Eigen::Matrix3d>& rotations,
                                 const std::vector<double>& weights,
                                 const Eigen::Matrix3d& reference);

// Eq. (11) at each time in times_ns over the sources that have a pose there
// (interpolated, within MaxGapNs); noise[i] belongs to sources[i]. Times no source
// covers get no pose: the result may hold fewer poses than times.
io::Trajectory VarianceWeightedAverage(const std::vector<PoseSource>& sources,
                                       const std::vector<SourceNoise>& noise,
                                       const std::vector<std::int64_t>& times_ns);

}  // namespace flue::fusion
