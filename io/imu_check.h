#pragma once

// Validation of a flight's IMU stream for `flue check`: rate, gaps, saturation and
// time overlap with the images (bad rows are found by the reader, io/imu.h). Every
// problem names the file and row.

#include <cstddef>
#include <string>

#include "io/dataset.h"
#include "io/problem.h"

namespace flue::io {

struct ImuCheckOptions {
  // An interval longer than this many median periods drops samples (warning). > 1.
  double gap_periods = 1.5;
  // An interval longer than this is an error: integrating across it is guesswork, s. > 0.
  double max_gap_s = 0.05;
  // This many consecutive rows at a channel's most extreme value mean the sensor
  // clipped. >= 2.
  int saturation_rows = 3;
  // Extremes below these magnitudes are motion, not a sensor's range: rad/s, m/s^2.
  double saturation_min_gyro_rad_s = 2.0;
  double saturation_min_accel_m_s2 = 15.0;
  // sensor.yaml's rate_hz and the measured rate may differ by this fraction. > 0.
  double rate_tolerance = 0.05;

  // Empty when the options are usable, else what is wrong.
  std::string Check() const;
};

struct ImuSummary {
  bool present = false;     // the flight has mav0/imu0/data.csv
  std::string folder;       // "mav0/imu0"
  std::size_t samples = 0;  // rows read
  std::size_t rejected_rows = 0;
  double duration_s = 0;
  double rate_hz = 0;          // from the median interval
  double nominal_rate_hz = 0;  // sensor.yaml's rate_hz; 0 when unknown
  std::size_t gaps = 0;        // intervals over gap_periods periods
  std::size_t dropped_samples = 0;
  double max_gap_ms = 0;
  std::size_t saturated_samples = 0;
  std::size_t frames_outside = 0;  // camera frames (in IMU time) outside the IMU's span
  bool noise_known = false;        // sensor.yaml gave every noise density and random walk
  ImuNoise noise;
};

// Records what is wrong in `problems`. Throws flue::InputError for invalid options.
ImuSummary CheckImu(const Dataset& dataset, const ImuCheckOptions& options, Problems& problems);

}  // namespace flue::io
