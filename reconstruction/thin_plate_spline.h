#pragma once

// A 2D thin-plate spline over an image, f(u) = sum_i c_i phi(|u - d_i|) + v^T (1, u),
// phi(r) = r^2 ln r, with its control points d_i on a regular rows x cols grid
// spanning the image (corners included) and the side conditions sum c_i = 0,
// sum c_i d_i = 0. Coordinates are scaled by the longer image side, so the
// basis is isotropic.

#include <vector>

#include <Eigen/Core>

namespace flue::recon {

class ThinPlateSpline {
 public:
  ThinPlateSpline(int width, int height, int rows = 5, int cols = 7);

  int width() const { return width_; }
  int height() const { return height_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int ControlPoints() const { return rows_ * cols_; }

  // The spline's parameters: the free coefficients z (c = N z keeps the side
  // conditions for any z) followed by the affine part v (3).
  int Parameters() const { return ControlPoints() - 3 + 3; }
  void SetParameters(const Eigen::VectorXd& x) { parameters_ = x; }
  const Eigen::VectorXd& parameters() const { return parameters_; }
  // The control-point coefficients c (they sum to zero, as do c_i d_i).
  Eigen::VectorXd Coefficients() const;

  // One row of the design matrix: f(u) = Row(u) . parameters.
  Eigen::RowVectorXd Row(double u, double v) const;
  double Evaluate(double u, double v) const { return Row(u, v).dot(parameters_); }
  // Bending energy c^T Phi c as a quadratic form in the parameters.
  Eigen::MatrixXd BendingEnergy() const;
  // Control point i in pixels.
  Eigen::Vector2d ControlPoint(int i) const;

 private:
  Eigen::Vector2d Scaled(double u, double v) const { return Eigen::Vector2d(u, v) / scale_; }

  int width_, height_, rows_, cols_;
  double scale_;
  std::vector<Eigen::Vector2d> controls_;  // scaled coordinates
  Eigen::MatrixXd null_space_;             // K x (K - 3): c = N z
  Eigen::VectorXd parameters_;
};

}  // namespace flue::recon
