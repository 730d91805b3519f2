#pragma once

// `flue tags`: the AprilTag floor map of a flight's down-looking camera
// (reconstruction/tag_map.h) and every frame's pose from it. Writes
//   tags.json             the map: frame, origin tag, each tag's id, size, pose, corners
//   camera_poses.csv      EuRoC pose CSV of map_from_body (body = IMU, through the
//                         camchain's T_cam_imu), a source for `flue fuse`
//   camera_poses_cov.csv  t_ns and the 36 entries (row-major) of each pose's covariance,
//                         order x, y, z, rx, ry, rz (m, rad; rotation about the map axes)
//   summary.json          frames tried, with tags, posed, and the times of those without a
//                         pose (frames_without_pose_ns); tags; keyframes; residuals
// The times are the camera's shifted into IMU time by the camchain's timeshift_cam_imu.

#include <string>

#include "io/progress.h"
#include "reconstruction/tag_detection.h"
#include "reconstruction/tag_map.h"

namespace flue::pipeline {

struct TagsOptions {
  std::string flight_dir;       // EuRoC folder with camchain.yaml and mav0/<camera>
  std::string camera = "cam2";  // the down-looking camera
  std::string out_dir;          // created when missing
  recon::TagDetectorOptions detector;
  recon::TagMapOptions map;   // tag size, origin tag, keyframes
  ProgressCallback progress;  // stages "detecting", then the map's
  std::string Check() const;
};

struct TagsSummary {
  recon::TagMapSummary map;
  std::string first_frame, last_frame;  // files tried
  double seconds_detection = 0, seconds_map = 0;
};

// flue::InputError when the flight has no such camera, no frame shows a tag (the
// message names the frames tried) or the origin tag is never seen; flue::IoError for
// unreadable images or unwritable outputs.
TagsSummary RunTags(const TagsOptions& options);

}  // namespace flue::pipeline
