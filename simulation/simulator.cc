#include "simulation/simulator.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/error.h"
#include "io/frame_index.h"
#include "io/json_file.h"
#include "io/kalibr.h"
#include "io/pose_file.h"
#include "io/text_lines.h"
#include "simulation/flight_path.h"
#include "simulation/floor_tags.h"
#include "simulation/ground_truth.h"
#include "simulation/imu.h"
#include "simulation/noise.h"
#include "simulation/pose_sources.h"
#include "simulation/rig.h"

namespace flue::sim {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kStartNs = 1'700'000'000'000'000'000LL;
constexpr double kPoseRateHz = 100.0;

void MakeDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create: " + ec.message());
}

// Renders and writes every stereo pair; returns the frame records per camera.
std::vector<std::vector<io::FrameRecord>> RenderFlight(
    const SimulateOptions& o, const Chimney& chimney, const HelixPath& path,
    const std::vector<io::CameraCalibration>& rig, const std::vector<Vignetting>& vignetting,
    int pairs, const fs::path& root) {
  ImageFormation formation;
  formation.noise = o.noise;
  formation.blur_samples = o.blur_samples;
  if (!o.led) {  // uniform light of the LED's strength at the standoff
    formation.led_power = 0;
    formation.ambient = 1;
  }
  std::vector<RayTable> rays;
  std::vector<cv::Mat> gains;
  for (std::size_t c = 0; c < rig.size(); ++c) {
    rays.emplace_back(rig[c].camera);
    gains.push_back(vignetting[c].GainImage(o.width, o.height));
  }
  std::vector<std::vector<io::FrameRecord>> frames(rig.size());
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / o.rate_hz));
  // PNG encoding of one pair overlaps the rendering of the next.
  std::future<void> writing;
  // Images reused from pair to pair: the linear ones, and two sets of sensor images, one
  // written out while the next pair renders into the other.
  std::vector<cv::Mat> linear(rig.size());
  std::array<std::vector<cv::Mat>, 2> sensor;
  sensor.fill(std::vector<cv::Mat>(rig.size()));
  for (int i = 0; i < pairs; ++i) {
    const std::int64_t t_ns = kStartNs + i * period_ns;
    const double t_s = i * (1.0 / o.rate_hz);
    std::vector<std::pair<fs::path, cv::Mat>> images;
    for (std::size_t c = 0; c < rig.size(); ++c) {
      const Eigen::Isometry3d body_from_cam = rig[c].cam_from_body.inverse();
      const PoseAt world_from_cam = [&](double dt) {
        return path.WorldFromBody(t_s + dt) * body_from_cam;
      };
      RenderLinear(chimney, rays[c], world_from_cam, formation, gains[c], &linear[c]);
      const std::string file = std::to_string(t_ns) + ".png";
      cv::Mat& image = sensor[i % 2][c];  // its last writer finished before this pair began
      ToSensorImage(linear[c], formation, Hash(o.seed, static_cast<std::uint64_t>(i), c), &image);
      images.emplace_back(root / "mav0" / rig[c].name / "data" / file, image);
      frames[c].push_back({t_ns, file, 0});
    }
    if (writing.valid()) writing.get();
    writing = std::async(std::launch::async, [images = std::move(images)] {
      for (const auto& [png, image] : images) {
        // Huffman coding only: sensor noise leaves LZ77 nothing to match (the same size, 8 %
        // faster than OpenCV's default run-length strategy on these images).
        if (!cv::imwrite(png.string(), image,
                         {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY})) {
          throw IoError(png.string() + ": cannot write image");
        }
      }
    });
    ReportProgress(o.progress,
                   {"rendering", static_cast<std::size_t>(i + 1), static_cast<std::size_t>(pairs)});
  }
  if (writing.valid()) writing.get();
  return frames;
}

io::Trajectory TruthTrajectory(const HelixPath& path, double duration_s) {
  std::vector<io::StampedPose> poses;
  for (int k = -static_cast<int>(kPoseRateHz / 2);; ++k) {
    const double t = k / kPoseRateHz;
    if (t > duration_s + 0.5) break;
    poses.push_back(
        {kStartNs + static_cast<std::int64_t>(std::llround(t * 1e9)), path.WorldFromBody(t)});
  }
  return io::Trajectory(std::move(poses));
}

double PathLength(const io::Trajectory& t) {
  double length = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    length += (t.poses()[i].world_from_body.translation() -
               t.poses()[i - 1].world_from_body.translation())
                  .norm();
  }
  return length;
}

}  // namespace

std::string SimulateOptions::Check() const {
  if (out_dir.empty()) return "no output folder given";
  if (frames < 0 || frames > 100000) return "frames must be in [0, 100000]";
  if (width < 32 || height < 20 || width > 3840 || height > 2400)
    return "image size must be 32x20 to 3840x2400";
  if (!(rate_hz > 0 && rate_hz <= 100)) return "frame rate must be in (0, 100] Hz";
  if (!(baseline_m > 0.01 && baseline_m < 1)) return "baseline must be in (0.01, 1) m";
  if (defects < 0 || defects > 1000) return "defects must be in [0, 1000]";
  if (!(mesh_spacing_m == 0 || (mesh_spacing_m >= 0.002 && mesh_spacing_m <= 1))) {
    return "mesh spacing must be 0 (none) or in [0.002, 1] m";
  }
  if (blur_samples < 1 || blur_samples > 64) return "blur samples must be in [1, 64]";
  if (speed_mps < 0) return "speed must not be negative";
  if (down_camera && !(tag_size_m > 0.02 && tag_size_m < 0.5))
    return "tag size must be in (0.02, 0.5) m";
  return {};
}

SimulateSummary Simulate(const SimulateOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const ChimneyParams params = PresetParams(o.preset);
  const fs::path root(o.out_dir);
  std::error_code ec;
  if (fs::exists(root) && !fs::is_empty(root, ec)) {
    throw InputError(o.out_dir + ": exists and is not empty; choose a new folder");
  }
  const Chimney chimney(params, GenerateDefects(params, o.defects, Hash(o.seed, 0xdefec7)));
  const std::vector<io::CameraCalibration> rig =
      SimulatedRig({o.width, o.height, o.baseline_m, o.rate_hz});
  const std::vector<Vignetting> vignetting = SimulatedVignetting(rig);
  HelixOptions helix;
  helix.standoff_m = o.standoff_m;
  helix.speed_mps =
      o.speed_mps > 0 ? o.speed_mps : (params.shape == ChimneyShape::kOctagon ? 0.5 : 1.5);
  helix.overlap = o.overlap;
  helix.vertical_fov_rad = VerticalFovRad(rig[0].camera);
  const HelixPath path(chimney, helix);
  const int pairs =
      o.frames > 0 ? o.frames : std::max(2, static_cast<int>(path.DurationS() * o.rate_hz) + 1);
  const double duration_s = (pairs - 1) / o.rate_hz;

  for (const auto& cam : rig) MakeDir(root / "mav0" / cam.name / "data");
  MakeDir(root / "ground_truth");
  const auto frames = RenderFlight(o, chimney, path, rig, vignetting, pairs, root);
  for (std::size_t c = 0; c < rig.size(); ++c) {
    const fs::path dir = root / "mav0" / rig[c].name;
    io::WriteFrameCsv((dir / "data.csv").string(),
                      io::FrameIndex((dir / "data").string(), frames[c]));
    io::WriteEurocSensorYaml((dir / "sensor.yaml").string(), rig[c]);
  }
  std::vector<io::CameraCalibration> chain = rig;
  std::vector<FloorTag> tags;
  if (o.down_camera) {
    FloorTagOptions floor;
    floor.tag_size_m = o.tag_size_m;
    floor.spacing_m = std::max(floor.spacing_m, 3 * o.tag_size_m);  // room for big panels
    tags = LayFloorTags(chimney, floor, Hash(o.seed, 0x7a65));
    chain.push_back(DownCamera(floor, o.rate_hz, rig.back()));
    const FloorRenderer renderer(chimney, tags, chain.back().camera, floor.supersample);
    RenderDownCamera(renderer, path, chain.back(), pairs, kStartNs,
                     static_cast<std::int64_t>(std::llround(1e9 / o.rate_hz)), o.noise, o.seed,
                     root.string(), o.progress);
    WriteTagsJson((root / "ground_truth" / "tags.json").string(), tags);
  }
  io::WriteCamchain((root / "camchain.yaml").string(), chain);

  const io::Trajectory truth = TruthTrajectory(path, duration_s);
  OnboardErrors errors;
  errors.yaw_misregistration_deg = 20 * Uniform(Hash(o.seed, 0x9a3)) - 10;
  const io::Trajectory onboard = OnboardEstimate(truth, errors, Hash(o.seed, 0x0b0a4d));
  io::WriteEurocPoses((root / "poses.csv").string(), onboard);
  io::WriteTumPoses((root / "poses.tum").string(), onboard);
  io::WriteEurocPoses((root / "ground_truth" / "trajectory.csv").string(), truth);
  io::WriteTumPoses((root / "ground_truth" / "trajectory.tum").string(), truth);
  // The IMU over the whole true trajectory (half a second either side of the frames),
  // on its own random stream: the files above stay the bytes they were.
  const SimulatedImu imu =
      SimulateImu(path, kStartNs, -0.5, duration_s + 0.5, ImuSimOptions(), Hash(o.seed, 0x1a0));
  MakeDir(root / "mav0" / "imu0");
  io::WriteImuCsv((root / "mav0" / "imu0" / "data.csv").string(), imu.samples);
  io::WriteImuSensorYaml((root / "mav0" / "imu0" / "sensor.yaml").string(), imu.calibration);
  WriteImuBiasCsv((root / "ground_truth" / "imu0_bias.csv").string(), imu.bias);
  // The pose sources besides the IMU, each on its own random stream (simulation/pose_sources.h).
  const PoseSourcesOptions source_options;
  MakeDir(root / "sources");
  WritePoseSources((root / "sources").string(),
                   SimulatePoseSources(path, kStartNs, duration_s, params.z_min_m, source_options,
                                       Hash(o.seed, 0x5005ce)),
                   source_options);

  SimulateSummary summary;
  if (o.mesh_spacing_m > 0) {
    const io::Mesh mesh = WallMesh(chimney, o.mesh_spacing_m, o.progress);
    io::WritePly((root / "ground_truth" / "mesh.ply").string(), mesh);
    summary.mesh_vertices = mesh.vertices.size();
    summary.mesh_faces = mesh.faces.size();
  }
  WriteDefectsJson((root / "ground_truth" / "defects.json").string(), chimney);
  WriteVignetting((root / "ground_truth").string(), vignetting, o.width, o.height);

  summary.stereo_pairs = pairs;
  summary.duration_s = duration_s;
  summary.path_length_m = PathLength(truth);
  summary.yaw_misregistration_deg = errors.yaw_misregistration_deg;
  summary.defects = static_cast<int>(chimney.defects().size());
  nlohmann::json summary_json = {{"preset", o.preset},
                                 {"seed", o.seed},
                                 {"stereo_pairs", pairs},
                                 {"image_size", {o.width, o.height}},
                                 {"rate_hz", o.rate_hz},
                                 {"duration_s", duration_s},
                                 {"path_length_m", summary.path_length_m},
                                 {"helix_pitch_m", path.PitchM()},
                                 {"speed_mps", helix.speed_mps},
                                 {"standoff_m", o.standoff_m},
                                 {"baseline_m", o.baseline_m},
                                 {"yaw_misregistration_deg", errors.yaw_misregistration_deg},
                                 {"chimney",
                                  {{"z_min_m", params.z_min_m},
                                   {"z_max_m", params.z_max_m},
                                   {"inradius_bottom_m", params.inradius_bottom_m},
                                   {"inradius_top_m", params.inradius_top_m},
                                   {"ovality", params.ovality}}},
                                 {"defects", summary.defects},
                                 {"mesh_vertices", summary.mesh_vertices},
                                 {"mesh_faces", summary.mesh_faces},
                                 {"noise", o.noise},
                                 {"led", o.led},
                                 {"blur_samples", o.blur_samples}};
  if (o.down_camera) {
    summary_json["down_camera"] = {{"camera", "cam2"},
                                   {"tags", tags.size()},
                                   {"tag_family", "tag36h11"},
                                   {"tag_size_m", o.tag_size_m}};
  }
  io::WriteJsonFile((root / "summary.json").string(), summary_json);
  return summary;
}

}  // namespace flue::sim
