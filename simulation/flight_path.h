#pragma once

// The simulated drone's path: a helix climbing inside the chimney at a fixed
// standoff from the wall, body x facing the wall, with the vertical pitch that
// gives the requested overlap between turns. (The missions issue's coverage
// planner replaces the pitch rule when it lands.) Also the "onboard estimate"
// of that path with the errors a laser-localised MAV makes.

#include <cstdint>

#include <Eigen/Geometry>

#include "io/trajectory.h"
#include "simulation/chimney.h"

namespace flue::sim {

struct HelixOptions {
  double standoff_m = 1.5;  // from the wall's inscribed radius
  double speed_mps = 1.5;   // along the path
  double overlap = 0.5;     // between the image footprints of neighbouring turns
  double vertical_fov_rad = 1.39;
  double start_height_m = 1.0;  // above the section's floor
};

class HelixPath {
 public:
  // Throws flue::InputError when the standoff leaves no room inside the chimney.
  HelixPath(const Chimney& chimney, const HelixOptions& options);

  Eigen::Isometry3d WorldFromBody(double t_s) const;
  double PitchM() const { return pitch_m_; }
  // Time at which the footprint reaches the top of the section.
  double DurationS() const { return duration_s_; }

 private:
  const Chimney& chimney_;
  HelixOptions options_;
  double pitch_m_ = 1;
  double duration_s_ = 0;
};

struct OnboardErrors {
  double yaw_misregistration_deg = 0;  // drawn in [-10, 10]
  double laser_noise_m = 0.02;         // 2 Hz position noise, per axis
  double laser_yaw_noise_deg = 0.3;
  double drift_m_per_sqrt_s = 0.01;  // visual-odometry random walk
};

// The onboard estimate of `truth`: yaw misregistration about the chimney axis,
// 2 Hz noise interpolated between knots, and a random-walk drift.
io::Trajectory OnboardEstimate(const io::Trajectory& truth, const OnboardErrors& errors,
                               std::uint64_t seed);

}  // namespace flue::sim
