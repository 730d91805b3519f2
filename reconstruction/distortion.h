#pragma once

// Lens distortion of normalised image coordinates, templated for Ceres' Jets:
// the models of io::DistortionModel, with the coefficients in OpenCV's order.

#include <cmath>

#include "io/camera.h"

namespace flue::recon {

// C is the coefficients' type: a Jet where they are refined, double where held.
template <typename T, typename C>
void Distort(io::DistortionModel model, const C* d, const T& x, const T& y, T* xd, T* yd) {
  switch (model) {
    case io::DistortionModel::kNone:
      *xd = x;
      *yd = y;
      return;
    case io::DistortionModel::kRadTan: {  // OpenCV's k1, k2, p1, p2
      const T r2 = x * x + y * y;
      const T radial = T(1) + d[0] * r2 + d[1] * r2 * r2;
      *xd = x * radial + T(2) * d[2] * x * y + d[3] * (r2 + T(2) * x * x);
      *yd = y * radial + d[2] * (r2 + T(2) * y * y) + T(2) * d[3] * x * y;
      return;
    }
    case io::DistortionModel::kEquidistant: {  // OpenCV fisheye's k1..k4
      using std::atan;
      using std::sqrt;
      const T r2 = x * x + y * y;
      if (r2 < T(1e-16)) {
        *xd = x;
        *yd = y;
        return;
      }
      const T r = sqrt(r2);
      const T theta = atan(r), t2 = theta * theta;
      const T theta_d = theta * (T(1) + t2 * (d[0] + t2 * (d[1] + t2 * (d[2] + t2 * d[3]))));
      *xd = x * theta_d / r;
      *yd = y * theta_d / r;
      return;
    }
  }
}

}  // namespace flue::recon
