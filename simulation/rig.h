#pragma once

// The simulated vertical stereo rig: two global-shutter colour cameras, 1920x1200
// native, cam0 above cam1, each turned 90 degrees about its optical axis and
// looking along the body's x axis (toward the wall). Smaller image sizes scale
// the intrinsics, so every size sees the same field of view.

#include <vector>

#include "io/calibration.h"
#include "simulation/renderer.h"

namespace flue::sim {

struct RigOptions {
  int width = 960;
  int height = 600;
  double baseline_m = 0.2;
  double rate_hz = 10.0;
};

std::vector<io::CameraCalibration> SimulatedRig(const RigOptions& options);
// Ground-truth vignetting of each camera of SimulatedRig (slightly different lenses).
std::vector<Vignetting> SimulatedVignetting(const std::vector<io::CameraCalibration>& rig);

// Vertical field of view of the rig (along image x, the long side), radians.
double VerticalFovRad(const io::Camera& camera);

}  // namespace flue::sim
