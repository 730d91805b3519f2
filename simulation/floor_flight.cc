#include "simulation/floor_flight.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "io/error.h"
#include "io/frame_index.h"
#include "io/kalibr.h"
#include "io/pose_file.h"
#include "simulation/floor_scene_renderer.h"
#include "simulation/floor_tags.h"
#include "simulation/noise.h"
#include "simulation/rig.h"

namespace flue::sim {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kStartNs = 1'700'000'000'000'000'000LL;  // as the helix flights

void MakeDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create: " + ec.message());
}

// Down at descent_mps to the hover height, drifting sideways along a slowly turning yaw.
Eigen::Isometry3d WorldFromBody(const FloorFlightOptions& o, double t_s, double duration_s) {
  const double z = std::max(o.hover_height_m, o.start_height_m - o.descent_mps * t_s);
  const double yaw = 0.2 + 0.05 * t_s;
  const double along = o.drift_mps * (t_s - 0.5 * duration_s);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() =
      Eigen::Vector3d(along * std::cos(0.2), along * std::sin(0.2), o.scene.floor_z_m + z);
  return pose;
}

}  // namespace

std::string FloorFlightOptions::Check() const {
  if (std::string e = scene.Check(); !e.empty()) return e;
  if (out_dir.empty()) return "no output folder given";
  if (frames < 0) return "frames must not be negative";
  if (!(rate_hz > 0 && rate_hz <= 100)) return "rate must be in (0, 100] Hz";
  if (!(hover_height_m > 0.5 && start_height_m >= hover_height_m))
    return "heights must satisfy 0.5 < hover <= start (m above the floor)";
  if (!(descent_mps > 0 && drift_mps >= 0 && hover_s >= 0))
    return "descent speed must be positive, drift and hover not negative";
  if (supersample < 1 || supersample > 8) return "supersampling must be in [1, 8]";
  if (!(truth_cell_m > 0)) return "the true height map's cell must be positive";
  FloorTagOptions camera;
  camera.width = width;
  camera.height = height;
  return camera.Check();
}

FloorFlightSummary SimulateFloorFlight(const FloorFlightOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const fs::path root(o.out_dir);
  if (fs::exists(root) && !fs::is_empty(root))
    throw InputError(o.out_dir + ": not empty; simulate into a new folder");
  const FloorScene scene(o.scene, o.seed);
  FloorTagOptions camera_options;
  camera_options.width = o.width;
  camera_options.height = o.height;
  std::vector<io::CameraCalibration> chain = SimulatedRig({});
  chain.push_back(DownCamera(camera_options, o.rate_hz, chain.back()));
  const io::CameraCalibration& cam2 = chain.back();
  FloorRenderOptions render;
  render.supersample = o.supersample;
  const FloorSceneRenderer renderer(scene, cam2.camera, render);

  const double descent_s = (o.start_height_m - o.hover_height_m) / o.descent_mps;
  const int frames = o.frames > 0
                         ? o.frames
                         : std::max(2, static_cast<int>((descent_s + o.hover_s) * o.rate_hz) + 1);
  const double duration_s = (frames - 1) / o.rate_hz;
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / o.rate_hz));
  const fs::path cam_dir = root / "mav0" / "cam2";
  MakeDir(cam_dir / "data");
  MakeDir(root / "ground_truth");
  const Eigen::Isometry3d body_from_cam = cam2.cam_from_body.inverse();
  std::vector<io::FrameRecord> records;
  std::vector<io::StampedPose> poses;
  for (int i = 0; i < frames; ++i) {
    const std::int64_t t_ns = kStartNs + i * period_ns;
    const Eigen::Isometry3d world_from_body = WorldFromBody(o, i / o.rate_hz, duration_s);
    const cv::Mat image = renderer.Render(world_from_body * body_from_cam, o.noise,
                                          Hash(o.seed, static_cast<std::uint64_t>(i), 0xf1));
    const std::string file = std::to_string(t_ns) + ".png";
    const fs::path png = cam_dir / "data" / file;
    if (!cv::imwrite(png.string(), image)) throw IoError(png.string() + ": cannot write image");
    records.push_back({t_ns, file, 0});
    poses.push_back({t_ns, world_from_body});
    ReportProgress(o.progress, {"floor flight", static_cast<std::size_t>(i + 1),
                                static_cast<std::size_t>(frames)});
  }
  io::WriteFrameCsv((cam_dir / "data.csv").string(),
                    io::FrameIndex((cam_dir / "data").string(), records));
  io::WriteEurocSensorYaml((cam_dir / "sensor.yaml").string(), cam2);
  io::WriteCamchain((root / "camchain.yaml").string(), chain);
  const io::Trajectory truth(std::move(poses));
  io::WriteEurocPoses((root / "poses.csv").string(), truth);
  io::WriteEurocPoses((root / "ground_truth" / "trajectory.csv").string(), truth);
  const io::ElevationGrid height = scene.TrueHeightMap(o.truth_cell_m);
  io::WriteElevationGrid((root / "ground_truth" / "height").string(), height,
                         R"j({"source": "flue simulate --floor (ground truth)"})j");
  std::ofstream json(root / "ground_truth" / "floor.json");
  json << scene.DescribeJson() << "\n";
  if (!json) throw IoError((root / "ground_truth" / "floor.json").string() + ": cannot write");

  FloorFlightSummary s;
  s.frames = frames;
  s.duration_s = duration_s;
  s.truth_cells = height.width * height.height;
  return s;
}

}  // namespace flue::sim
