#pragma once

// The AprilTag frame shared by the simulator's floor tags and the tag map
// (apriltag's own convention, apriltag_pose.c): origin at the tag's centre, x to the
// right and y down in the tag's image as apriltag_to_image draws it, z into the tag
// (away from a viewer who reads it). The size is the edge of the black square.
// Corner k is apriltag_detection_t::p[k]: counter-clockwise in the image, starting
// at the bottom left.

#include <array>

#include <Eigen/Core>

namespace flue::io {

inline std::array<Eigen::Vector3d, 4> TagCornersInTag(double size_m) {
  const double h = size_m / 2;
  return {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0), Eigen::Vector3d(h, -h, 0),
          Eigen::Vector3d(-h, -h, 0)};
}

}  // namespace flue::io
