#pragma once

// `flue simulate`: a synthetic flight with ground truth. Writes
//   OUT/mav0/camN/{data.csv, data/*.png, sensor.yaml}, OUT/camchain.yaml  the recording
//   OUT/poses.csv, OUT/poses.tum                     onboard estimate (world_from_body)
//   OUT/ground_truth/trajectory.{csv,tum}            true world_from_body
//   OUT/mav0/imu0/data.csv, sensor.yaml              200 Hz IMU, ADIS16448 noise (simulation/imu.h)
//   OUT/ground_truth/imu0_bias.csv                   its true biases
//   OUT/sources/{laser,vo,tags}.csv, sources.json    simulated pose sources (pose_sources.h)
//   OUT/ground_truth/mesh.ply                        wall geometry + albedo (binary PLY)
//   OUT/ground_truth/vignetting.json, vignetting_camN.png (16-bit, V * 65535)
//   OUT/ground_truth/defects.json                    defects in the chimney frame and (u, v)
//   OUT/summary.json
// With down_camera also OUT/mav0/cam2 (a down-looking camera, cam2 in camchain.yaml) and
//   OUT/ground_truth/tags.json (the floor's AprilTags, simulation/floor_tags.h).
// The same options and seed give byte-identical files.

#include <cstdint>
#include <string>

#include "io/progress.h"

namespace flue::sim {

struct SimulateOptions {
  std::string preset = "mockup";  // see PresetNames()
  std::string out_dir;            // new or empty folder
  std::uint64_t seed = 1;
  int frames = 0;   // stereo pairs; 0 = the whole helix up the section
  int width = 960;  // image size; intrinsics scale from 1920x1200
  int height = 600;
  double rate_hz = 10.0;
  double standoff_m = 1.5;
  double speed_mps = 0;  // 0 = the preset's (industrial 1.5, mockup 0.5)
  double overlap = 0.5;
  double baseline_m = 0.2;
  int defects = 9;
  double mesh_spacing_m = 0.01;  // ground-truth mesh grid; 0 = no mesh
  bool noise = true;
  bool led = true;            // false: uniform ambient light (the lens vignetting alone remains)
  int blur_samples = 1;       // > 1 adds motion blur
  bool down_camera = false;   // cam2 looking down at tag36h11 LED panels on the floor
  double tag_size_m = 0.16;   // the floor tags' black square, with down_camera
  ProgressCallback progress;  // stages "rendering", "down camera", "ground truth mesh"

  std::string Check() const;  // empty when usable
};

struct SimulateSummary {
  int stereo_pairs = 0;
  double duration_s = 0;
  double path_length_m = 0;
  double yaw_misregistration_deg = 0;
  std::size_t mesh_vertices = 0;
  std::size_t mesh_faces = 0;
  int defects = 0;
};

// flue::InputError for bad options or a non-empty output folder, flue::IoError
// when writing fails, flue::Cancelled when the progress callback says stop.
SimulateSummary Simulate(const SimulateOptions& options);

}  // namespace flue::sim
