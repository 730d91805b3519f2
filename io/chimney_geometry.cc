#include "io/chimney_geometry.h"

namespace flue::io {

std::string ChimneyGeometry::Check() const {
  if (!(inradius_bottom_m > 0 && inradius_top_m > 0)) return "chimney inradii must be positive";
  if (!(height_m > 0)) return "chimney height must be positive";
  return {};
}

Eigen::Isometry3d ChimneyAxis::ChimneyFromWorld() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::Quaterniond::FromTwoVectors(axis, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = -(t.linear() * base);
  return t;
}

}  // namespace flue::io
