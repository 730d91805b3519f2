#include "reconstruction/thin_plate_spline.h"

#include <cmath>

#include <Eigen/Dense>

namespace flue::recon {

namespace {

double Phi(double r) { return r > 1e-12 ? r * r * std::log(r) : 0.0; }

}  // namespace

ThinPlateSpline::ThinPlateSpline(int width, int height, int rows, int cols)
    : width_(width),
      height_(height),
      rows_(rows),
      cols_(cols),
      scale_(static_cast<double>(std::max(width, height))) {
  for (int i = 0; i < rows_; ++i) {
    for (int j = 0; j < cols_; ++j) {
      controls_.push_back(
          Scaled((width_ - 1.0) * j / (cols_ - 1), (height_ - 1.0) * i / (rows_ - 1)));
    }
  }
  // Side conditions P^T c = 0 with P = [1, d_x, d_y]: c lies in the null space
  // of P^T, spanned by the last K - 3 left singular vectors of P.
  const int k = ControlPoints();
  Eigen::MatrixXd p(k, 3);
  for (int i = 0; i < k; ++i) p.row(i) << 1, controls_[i].x(), controls_[i].y();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(p, Eigen::ComputeFullU);
  null_space_ = svd.matrixU().rightCols(k - 3);
  parameters_ = Eigen::VectorXd::Zero(Parameters());
}

Eigen::Vector2d ThinPlateSpline::ControlPoint(int i) const { return controls_.at(i) * scale_; }

Eigen::VectorXd ThinPlateSpline::Coefficients() const {
  return null_space_ * parameters_.head(ControlPoints() - 3);
}

Eigen::RowVectorXd ThinPlateSpline::Row(double u, double v) const {
  const int k = ControlPoints();
  const Eigen::Vector2d x = Scaled(u, v);
  Eigen::RowVectorXd phi(k);
  for (int i = 0; i < k; ++i) phi[i] = Phi((x - controls_[i]).norm());
  Eigen::RowVectorXd row(Parameters());
  row.head(k - 3) = phi * null_space_;
  row.tail(3) << 1, x.x(), x.y();
  return row;
}

Eigen::MatrixXd ThinPlateSpline::BendingEnergy() const {
  const int k = ControlPoints();
  Eigen::MatrixXd phi(k, k);
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) phi(i, j) = Phi((controls_[i] - controls_[j]).norm());
  }
  Eigen::MatrixXd energy = Eigen::MatrixXd::Zero(Parameters(), Parameters());
  // phi = r^2 ln r is conditionally positive definite of order 2: on the side
  // conditions c^T Phi c > 0, the spline's bending energy (up to a constant).
  energy.topLeftCorner(k - 3, k - 3) = null_space_.transpose() * phi * null_space_;
  return energy;
}

}  // namespace flue::recon
