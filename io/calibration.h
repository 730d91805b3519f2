#pragma once

// What the calibration of one camera of a flight says: its model, where it sits
// on the body (IMU) and how its clock relates to the IMU's.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/camera.h"

namespace flue::io {

struct CameraCalibration {
  std::string name;  // "cam0", "cam1": the camchain key and the mav0 folder name
  Camera camera{1, 1, {1, 1, 0, 0}};
  // Kalibr's T_cam_imu. Identity when the file gave none (has_cam_from_body false).
  Eigen::Isometry3d cam_from_body = Eigen::Isometry3d::Identity();
  bool has_cam_from_body = false;
  // Kalibr's T_cn_cnm1: this camera from the previous one in the chain.
  std::optional<Eigen::Isometry3d> cam_from_previous;
  // Kalibr's timeshift_cam_imu: t_imu = t_cam + shift, seconds.
  double timeshift_cam_imu_s = 0.0;
  double rate_hz = 0.0;  // from EuRoC's sensor.yaml when given; 0 when unknown
};

// cam1_from_cam0 of the first two cameras: from T_cn_cnm1 when given, else from
// both T_cam_imu. nullopt when neither says it.
std::optional<Eigen::Isometry3d> Cam1FromCam0(const std::vector<CameraCalibration>& cameras);

}  // namespace flue::io
