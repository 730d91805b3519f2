#pragma once

// A recorded flight: EuRoC/ASL folders, a calibration and a trajectory, tied
// together. The layout read (FLIGHT is the folder given on the command line):
//   FLIGHT/mav0/camN/data.csv, FLIGHT/mav0/camN/data/*.png   frames, N = 0, 1, ...
//   FLIGHT/camchain.yaml (or one *camchain*.yaml in FLIGHT)   Kalibr calibration,
//     else FLIGHT/mav0/camN/sensor.yaml                      EuRoC calibration
//   FLIGHT/mav0/imu0/data.csv, FLIGHT/mav0/imu0/sensor.yaml  IMU (optional, io/imu.h)
//   FLIGHT/poses.csv (EuRoC CSV), FLIGHT/poses.tum or .txt  world_from_body, the prior
//   FLIGHT/mav0/state_groundtruth_estimate0/data.csv         EuRoC's ground truth (Vicon /
//     Leica): read into Dataset::ground_truth, never taken as the poses unless given
//     explicitly as DatasetOptions::poses_path
// Explicit paths in DatasetOptions override the search.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/calibration.h"
#include "io/frame_index.h"
#include "io/imu.h"
#include "io/problem.h"
#include "io/progress.h"
#include "io/stereo_rig.h"
#include "io/trajectory.h"

namespace flue::io {

struct DatasetOptions {
  std::string root;              // the flight folder
  std::string calibration_path;  // empty: search as above
  std::string poses_path;        // empty: search as above; "none" to ignore poses
  std::string ground_truth_path;  // empty: search as above; "none" to ignore ground truth
  // Frames of cam0 and cam1 further apart than this fraction of the frame
  // period do not form a stereo pair. Range (0, 0.5].
  double stereo_tolerance = 0.25;
  // Poses further apart than this do not interpolate a frame between them, s.
  double max_pose_gap_s = 0.5;

  // Empty when the options are usable, else what is wrong.
  std::string Check() const;
};

struct CameraStream {
  std::string folder;  // "mav0/cam0", relative to the root
  CameraCalibration calibration;
  FrameIndex frames;
  // Frame i's image relative to the flight root, "mav0/cam0/data/<file>": how
  // models of the flight (COLMAP's image names) and messages name it.
  std::string RelativePath(std::size_t i) const;
};

struct StereoPair {
  std::size_t frame0 = 0;    // index into cameras[0].frames
  std::size_t frame1 = 0;    // index into cameras[1].frames
  std::int64_t skew_ns = 0;  // t1 - t0
};

struct Dataset {
  std::string root;
  std::string calibration_file;       // relative to root when inside it
  std::string poses_file;             // empty when the flight has none
  std::vector<CameraStream> cameras;  // only calibrated streams with a data.csv
  Trajectory trajectory;              // world_from_body; empty without poses
  std::string ground_truth_file;      // empty when the flight has none
  Trajectory ground_truth;            // world_from_body, true; for evaluation only
  std::vector<StereoPair> stereo_pairs;
  std::optional<ImuStream> imu;       // when the flight has mav0/imu0/data.csv
  double max_pose_gap_s = 0.5;
  Problems problems;  // what reading found; LoadDataset leaves only warnings

  // The first two cameras as a rig; nullopt when fewer or their relative pose is unknown.
  std::optional<StereoRig> Rig() const;
  // Body pose at the exposure of frame i of camera c (camera time + timeshift).
  PoseSample BodyPoseAtFrame(std::size_t c, std::size_t i) const;
};

// Reads everything that can be read and records every problem in
// Dataset::problems; never throws for bad content (only flue::InputError for
// invalid options). Does not open the images.
Dataset ReadDatasetTolerant(const DatasetOptions& options);

// Strict: throws flue::InputError listing the errors of a bad flight.
Dataset LoadDataset(const DatasetOptions& options);

// Median interval between consecutive frames, ns; 0 with fewer than two frames.
std::int64_t MedianFramePeriodNs(const FrameIndex& frames);

}  // namespace flue::io
