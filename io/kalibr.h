#pragma once

// Kalibr camchain.yaml (and camchain-imucam.yaml) and EuRoC/ASL sensor.yaml.
//
// camchain:  camN: {camera_model: pinhole, intrinsics: [fu, fv, pu, pv],
//                   distortion_model: radtan | equidistant | none,
//                   distortion_coeffs: [...], resolution: [w, h],
//                   T_cam_imu: 4x4 (cam_from_imu), T_cn_cnm1: 4x4 (camN from camN-1),
//                   timeshift_cam_imu: s (t_imu = t_cam + shift), rostopic, cam_overlaps}
// sensor.yaml (EuRoC): {sensor_type: camera, T_BS: {rows, cols, data} (body_from_sensor,
//                   the inverse of Kalibr's T_cam_imu), rate_hz, resolution,
//                   camera_model, intrinsics, distortion_model: radial-tangential,
//                   distortion_coefficients}

#include <optional>
#include <string>
#include <vector>

#include "io/calibration.h"
#include "io/problem.h"

namespace flue::io {

struct CalibrationContents {
  std::vector<CameraCalibration> cameras;  // in chain order; only those that parsed
  Problems problems;
};

// Tolerant reads for validation; `place` names the file in problems.
CalibrationContents ReadCamchainTolerant(const std::string& path, const std::string& place);
// Reads one camera's EuRoC sensor.yaml; `name` becomes CameraCalibration::name.
CalibrationContents ReadEurocSensorYamlTolerant(const std::string& path, const std::string& place,
                                                const std::string& name);

// Strict read: throws flue::InputError with every problem of a bad file.
std::vector<CameraCalibration> ReadCamchain(const std::string& path);

// Writers (flue::IoError on failure). The camchain gets T_cn_cnm1 for every
// camera after the first that has cam_from_previous.
void WriteCamchain(const std::string& path, const std::vector<CameraCalibration>& cameras);
void WriteEurocSensorYaml(const std::string& path, const CameraCalibration& camera);

}  // namespace flue::io
