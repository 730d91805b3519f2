#pragma once

// The inertial stream of a flight, as EuRoC/ASL records it:
//   mav0/imu0/data.csv     "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],
//                           w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],
//                           a_RS_S_z [m s^-2]" (S = the IMU, R = the reference frame)
//   mav0/imu0/sensor.yaml  {sensor_type: imu, comment, T_BS: {rows, cols, data}
//                           (body_from_imu), rate_hz, gyroscope_noise_density
//                           [rad/s/sqrt(Hz)], gyroscope_random_walk [rad/s^2/sqrt(Hz)],
//                           accelerometer_noise_density [m/s^2/sqrt(Hz)],
//                           accelerometer_random_walk [m/s^3/sqrt(Hz)]}
// The camera-IMU extrinsics and clock offset are the cameras' (Kalibr's T_cam_imu and
// timeshift_cam_imu in io::CameraCalibration).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/problem.h"

namespace flue::io {

struct ImuSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();  // w_RS_S
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();  // a_RS_S, specific force
  int line = 0;  // data.csv line the sample came from (0 when not read from a file)
};

// Continuous-time noise of the sensor (Kalibr's and EuRoC's convention).
struct ImuNoise {
  double gyro_noise_density = 0;   // rad/s/sqrt(Hz)
  double gyro_random_walk = 0;     // rad/s^2/sqrt(Hz)
  double accel_noise_density = 0;  // m/s^2/sqrt(Hz)
  double accel_random_walk = 0;    // m/s^3/sqrt(Hz)
};

struct ImuCalibration {
  ImuNoise noise;
  double rate_hz = 0;                                               // nominal; 0 when unknown
  Eigen::Isometry3d body_from_imu = Eigen::Isometry3d::Identity();  // EuRoC's T_BS
  bool known = false;  // false: no sensor.yaml, the fields above are defaults
};

struct ImuStream {
  std::string folder = "mav0/imu0";  // relative to the flight root
  ImuCalibration calibration;
  std::vector<ImuSample> samples;  // the rows that parsed, in file order, times increasing
  std::size_t rejected_rows = 0;   // malformed, non-finite or out-of-order rows

  std::int64_t start_ns() const { return samples.empty() ? 0 : samples.front().t_ns; }
  std::int64_t end_ns() const { return samples.empty() ? 0 : samples.back().t_ns; }
};

struct ImuCsvContents {
  std::vector<ImuSample> samples;
  std::size_t rejected_rows = 0;
  Problems problems;  // one error per rejected row, "place:line: ..."
};

// Tolerant read for validation: a row that is malformed, holds a NaN or infinity,
// or is not after the previous one is reported as an error and skipped. `place`
// names the file in problems. Throws flue::IoError only when it cannot be read.
ImuCsvContents ReadImuCsvTolerant(const std::string& path, const std::string& place);

struct ImuCalibrationContents {
  ImuCalibration calibration;
  Problems problems;
};
ImuCalibrationContents ReadImuSensorYamlTolerant(const std::string& path, const std::string& place);

// Writers in the same formats; throw flue::IoError on failure.
void WriteImuCsv(const std::string& path, const std::vector<ImuSample>& samples);
void WriteImuSensorYaml(const std::string& path, const ImuCalibration& calibration);

}  // namespace flue::io
