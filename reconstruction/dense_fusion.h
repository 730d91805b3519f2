#pragma once

// The CPU dense path, for where COLMAP's patch_match_stereo cannot run (no
// CUDA): depth of every pixel from each rectified stereo pair with its known
// pose (SGBM, as the fast reconstruction's stereo), kept where the depth maps
// of neighbouring pairs agree, fused on a voxel grid into one coloured point
// cloud with normals, the input of Poisson meshing (COLMAP's fused.ply).
//
// Views are processed in sequence with a window of depth maps, so memory is
// bounded by 2 * neighbours + 1 depth maps plus the voxel grid.

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "io/mesh.h"
#include "io/progress.h"
#include "io/stereo_rig.h"
#include "reconstruction/stereo_features.h"

namespace flue::recon {

// The stereo settings of the fast reconstruction, but no depth beyond 4 m:
// the error grows with depth squared (at 1.5 m standoff the wall is seen at
// 1-3 m), and what lies further is rarely the wall (the simulator's chimney
// top opened onto surroundings 9 m away, which SGBM matched consistently).
inline StereoFeatureOptions DenseStereoDefaults() {
  StereoFeatureOptions o;
  o.max_depth_m = 4.0;
  return o;
}

struct DenseFusionOptions {
  StereoFeatureOptions stereo = DenseStereoDefaults();  // SGBM settings and the depth limits
  int stride_px = 1;                                    // use every n-th depth pixel in x and y
  int neighbours = 3;                // views either side (in sequence order) that check a depth
  int min_consistent = 1;            // how many of them must agree with it
  double max_relative_error = 0.01;  // agreement: |depth difference| <= this x depth
  int normal_step_px = 2;            // normals from depths this far apart
  double max_incidence_deg = 80;     // drop points seen more grazing than this
  double voxel_m = 0.005;            // fusion grid: one point per occupied cell
  int threads = 2;                   // depth maps computed at once
  std::string Check() const;
};

struct DenseFusionSummary {
  std::size_t views = 0;
  std::size_t depth_pixels = 0;  // pixels with a depth (after the stride)
  std::size_t consistent = 0;    // of those, confirmed by neighbours and with a normal
  std::size_t fused = 0;         // points after the voxel grid
  double seconds_depth = 0, seconds_fusion = 0;
};

// The stereo pair (cam0, cam1 images) of view i, 8-bit BGR or grey.
using StereoPairSource = std::function<std::pair<cv::Mat, cv::Mat>(std::size_t i)>;

// `world_from_cam0`: one pose per view, in sequence order. Returns vertices,
// normals (facing the cameras) and colours, no faces. Throws flue::InputError
// for invalid options, fewer than 2 views or images of the wrong size;
// flue::Cancelled when progress asks to stop.
io::Mesh FuseStereoDepth(const io::StereoRig& rig,
                         const std::vector<Eigen::Isometry3d>& world_from_cam0,
                         const StereoPairSource& images, const DenseFusionOptions& options,
                         const ProgressCallback& progress = {},
                         DenseFusionSummary* summary = nullptr);

}  // namespace flue::recon
