#pragma once

// Rigid transforms are Eigen::Isometry3d named target_from_source
// (ARCHITECTURE.md, "Frames and names"): p_in_world = world_from_body * p_in_body.

#include <string>

#include <Eigen/Geometry>

namespace flue::io {

// Builds a transform from a row-major 4x4 matrix as Kalibr and EuRoC write it.
// Throws flue::InputError naming `what` when the last row is not [0 0 0 1], a value
// is not finite or the rotation is not orthonormal within `tolerance`.
Eigen::Isometry3d IsometryFromMatrix(const Eigen::Matrix4d& m, const std::string& what,
                                     double tolerance = 1e-4);

// Angle of the rotation between two transforms, in degrees, and the distance
// between their translations, in metres.
double RotationDifferenceDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);
double TranslationDifferenceM(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

}  // namespace flue::io
