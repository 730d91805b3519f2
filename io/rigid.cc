#include "io/rigid.h"

#include <cmath>
#include <sstream>

#include <Eigen/SVD>

#include "io/error.h"

namespace flue::io {

Eigen::Isometry3d IsometryFromMatrix(const Eigen::Matrix4d& m, const std::string& what,
                                     double tolerance) {
  if (!m.allFinite()) throw InputError(what + ": matrix has a value that is not finite");
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    throw InputError(what + ": last row must be [0, 0, 0, 1]");
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double orthogonality = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
  if (orthogonality > tolerance || r.determinant() < 0) {
    std::ostringstream s;
    s << what << ": rotation is not orthonormal (|R^T R - I| = " << orthogonality
      << ", det = " << r.determinant() << ")";
    throw InputError(s.str());
  }
  // Project onto SO(3) so rounding in a text file does not accumulate.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = svd.matrixU() * svd.matrixV().transpose();
  out.translation() = m.topRightCorner<3, 1>();
  return out;
}

double RotationDifferenceDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::AngleAxisd d(a.linear().transpose() * b.linear());
  return std::abs(d.angle()) * 180.0 / M_PI;
}

double TranslationDifferenceM(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

}  // namespace flue::io
