#pragma once

// A small synthetic recording in the layout flue reads, made by flue itself: the
// README's demo runs on it and the ingest tests corrupt copies of it. The drone
// climbs a helix inside a cylindrical brick chimney, looking at the wall with a
// vertical stereo pair whose cameras are turned 90 degrees about their optical
// axes; the images are ray-cast from that geometry, so they agree with the
// calibration and poses written beside them. (The full simulator, with defects,
// vignetting and noise models, is a separate module.)

#include <cstdint>
#include <string>
#include <vector>

#include "io/calibration.h"
#include "io/progress.h"

namespace flue::io {

struct SampleFlightOptions {
  std::string out_dir;    // created; must be empty or absent
  int stereo_pairs = 40;  // frames per camera, >= 2
  int width = 480;        // image size; intrinsics scale from 1920x1200
  int height = 300;
  double rate_hz = 10.0;  // frame rate, (0, 200]
  double chimney_radius_m = 1.8;
  double standoff_m = 1.5;    // distance from the wall, < chimney_radius_m
  double baseline_m = 0.2;    // vertical distance between the cameras
  ProgressCallback progress;  // stage "rendering"

  std::string Check() const;  // empty when usable
};

struct SampleFlightSummary {
  std::string out_dir;
  std::size_t images = 0;
  std::size_t poses = 0;
  double duration_s = 0;
};

// The rig of the sample: cam0 above cam1, both facing the body's x axis.
std::vector<CameraCalibration> SampleRig(const SampleFlightOptions& options);

// Throws flue::InputError for bad options or a non-empty output folder,
// flue::IoError when writing fails.
SampleFlightSummary WriteSampleFlight(const SampleFlightOptions& options);

}  // namespace flue::io
