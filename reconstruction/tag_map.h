#pragma once

// AprilTag floor map, the inspection paper's tag SLAM: one distinguished tag defines
// the map frame; every tag is four corners at +-size/2 in its own frame
// (io/tag_corners.h); a tag seen for the first time is placed from the camera pose of
// that frame (PnP against the tags already mapped; one tag alone by IPPE-square);
// frames that moved far enough, or that placed a new tag, are keyframes; each tag is
// then fitted again against all the posed views of it (from both IPPE solutions); a Ceres
// bundle adjustment moves every tag but the origin and every keyframe's camera over all
// corner reprojections (the camera model of io/camera.h, distortion included). Then
// every frame that sees a mapped tag gets its pose by PnP against the refined map, with
// the covariance sigma^2 (J^T J)^-1 of that fit.
//
// Map frame: origin at the origin tag's centre, x along the tag's x, z out of the floor
// (the tag's -z), y = z x x. A level origin tag makes it gravity-aligned.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/camera.h"
#include "io/progress.h"
#include "reconstruction/tag_detection.h"

namespace flue::recon {

struct TagMapOptions {
  double tag_size_m = 0.16;  // edge of every tag's black square, m
  int origin_tag = -1;       // the tag that defines the frame; -1: the lowest id detected
  double keyframe_translation_m = 0.1;  // a frame this far from the last keyframe is one
  double keyframe_rotation_deg = 10;    // ... or turned this much
  // A tag is placed only from a view where its edge is this long (px), and a frame that
  // sees one mapped tag alone is posed only when that tag is this big.
  double min_init_edge_px = 20;
  // Tags smaller than this (edge, px) pose no frame: their corners are too few pixels
  // apart (0.16 m tags at 450 px focal length: above 6 m).
  double min_pose_edge_px = 12;
  int min_keyframe_views = 5;  // a tag seen in fewer keyframes adds the frames that see it
  double huber_px = 0.5;       // robust loss of the bundle adjustment
  double outlier_px = 1.0;     // a frame's pose is fitted again without corners further off
  int max_iterations = 100;
  // The body (IMU) frame the poses are given for: body_from_cam (identity: the camera).
  Eigen::Isometry3d body_from_cam = Eigen::Isometry3d::Identity();
  ProgressCallback progress;  // stages "placing tags", "bundle adjustment", "frame poses"
  std::string Check() const;
};

struct TagFrame {
  std::int64_t t_ns = 0;
  std::vector<TagDetection> tags;
};

struct MappedTag {
  int id = 0;
  Eigen::Isometry3d map_from_tag = Eigen::Isometry3d::Identity();
  std::array<Eigen::Vector3d, 4> corners_in_map;
  int observations = 0;  // frames that saw it
};

struct TagFramePose {
  std::int64_t t_ns = 0;
  Eigen::Isometry3d map_from_body = Eigen::Isometry3d::Identity();
  // Order x, y, z, rx, ry, rz: the body's position in the map (m) and a small rotation
  // about the map's axes (rad), map_from_body' = (Exp(r) R, p + dp).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  int tags = 0;       // mapped tags seen
  double rms_px = 0;  // corner reprojection error
};

struct TagMapSummary {
  int frames = 0, frames_with_tags = 0, frames_posed = 0, keyframes = 0, tags = 0;
  int origin_tag = -1;
  std::vector<int> unplaced_tags;  // detected, but never from a posed frame with a big view
  int observations = 0;            // tag sightings in keyframes, for the adjustment
  double initial_rms_px = 0, final_rms_px = 0;  // bundle adjustment, over all corners
  int iterations = 0;
  std::string solver_report;  // Ceres' termination message
  double frame_rms_px = 0;    // median over the posed frames
};

struct TagMap {
  std::vector<MappedTag> tags;      // by id
  std::vector<TagFramePose> poses;  // posed frames, in time order
  TagMapSummary summary;
};

// flue::InputError when no frame has a tag or the origin tag is never detected (the
// message lists the ids seen); flue::Cancelled when progress says stop.
TagMap BuildTagMap(const std::vector<TagFrame>& frames, const io::Camera& camera,
                   const TagMapOptions& options);

}  // namespace flue::recon
