#include "io/calibration.h"

namespace flue::io {

std::optional<Eigen::Isometry3d> Cam1FromCam0(const std::vector<CameraCalibration>& cameras) {
  if (cameras.size() < 2) return std::nullopt;
  if (cameras[1].cam_from_previous) return cameras[1].cam_from_previous;
  if (cameras[0].has_cam_from_body && cameras[1].has_cam_from_body) {
    return cameras[1].cam_from_body * cameras[0].cam_from_body.inverse();
  }
  return std::nullopt;
}

}  // namespace flue::io
