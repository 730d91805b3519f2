#pragma once

// The chimney floor seen by a down-looking camera: LED panels lying on the floor
// (z = the section's z_min_m), each carrying one tag36h11 tag (the bit patterns from
// Debian's libapriltag), on a jittered grid inside the chimney, and the camera cam2
// under the body looking straight down. A small ray-plane renderer draws the floor
// (supersampled, so that tag edges land at their sub-pixel place), the wall where a
// ray meets it first (the chimney's ray caster), the self-lit panels and the floor
// lit by the vehicle's LED. Ground truth: ground_truth/tags.json.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "io/calibration.h"
#include "io/frame_index.h"
#include "io/progress.h"
#include "simulation/chimney.h"
#include "simulation/flight_path.h"

namespace flue::sim {

struct FloorTagOptions {
  double tag_size_m = 0.16;    // edge of the black square, (0.02, 0.5) m
  double spacing_m = 0.6;      // grid of panels; at least 2.5 tag sizes
  double wall_margin_m = 0.3;  // no panel closer to the inscribed circle than this
  int width = 752;             // cam2's image, its focal length 450 px at 752 wide
  int height = 480;
  int supersample = 4;  // rays per pixel along each axis

  std::string Check() const;  // empty when usable
};

struct FloorTag {
  int id = 0;
  double size_m = 0;
  Eigen::Isometry3d world_from_tag = Eigen::Isometry3d::Identity();  // io/tag_corners.h frame
  std::array<Eigen::Vector3d, 4> corners_in_world;
};

// The panels of a chimney's floor: ids 0, 1, ... from the centre outwards, each turned by a
// random yaw and shifted by a random offset (from `seed`).
std::vector<FloorTag> LayFloorTags(const Chimney& chimney, const FloorTagOptions& options,
                                   std::uint64_t seed);

// cam2: looking along the body's -z, 0.1 m under the IMU, its own radtan lens.
// T_cn_cnm1 is taken from `previous` (the last camera of the chain).
io::CameraCalibration DownCamera(const FloorTagOptions& options, double rate_hz,
                                 const io::CameraCalibration& previous);

class FloorRenderer {
 public:
  FloorRenderer(const Chimney& chimney, std::vector<FloorTag> tags, const io::Camera& camera,
                int supersample);
  // The 8-bit grey image at world_from_cam; noise from `noise_key` when `noise`.
  cv::Mat Render(const Eigen::Isometry3d& world_from_cam, bool noise,
                 std::uint64_t noise_key) const;

 private:
  // Radiance of the floor along a ray; negative where the ray misses the floor.
  float FloorRadiance(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
  float WallRadiance(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;

  const Chimney& chimney_;
  std::vector<FloorTag> tags_;
  std::vector<std::array<std::uint8_t, 100>> patterns_;  // 10x10 cells, apriltag_to_image
  io::Camera camera_;
  int supersample_;
  std::vector<Eigen::Vector3f> corner_rays_;  // unit-z rays at pixel corners, (w+1) x (h+1)
  std::vector<Eigen::Isometry3d> tag_from_world_;
  double floor_z_ = 0, floor_radius_ = 0, cell_m_ = 1, grid_origin_ = 0;
  int grid_n_ = 0;
  std::vector<std::vector<int>> grid_;  // square cells -> the tags whose panel reaches in
};

// Renders cam2 along the path at t_ns = start_ns + i * period_ns, writes
// root/mav0/cam2/{data/*.png, data.csv, sensor.yaml}. Progress stage "down camera".
void RenderDownCamera(const FloorRenderer& renderer, const HelixPath& path,
                      const io::CameraCalibration& cam2, int frames, std::int64_t start_ns,
                      std::int64_t period_ns, bool noise, std::uint64_t seed,
                      const std::string& root, const ProgressCallback& progress);

// ground_truth/tags.json: the tag family, the frame convention, every tag's id, size,
// world_from_tag and corners in the world.
void WriteTagsJson(const std::string& path, const std::vector<FloorTag>& tags);

}  // namespace flue::sim
