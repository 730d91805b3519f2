#include "pipeline/tags_job.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/error.h"
#include "io/frame_index.h"
#include "io/json_file.h"
#include "io/kalibr.h"
#include "io/pose_file.h"
#include "io/stopwatch.h"
#include "io/trajectory.h"

namespace flue::pipeline {

namespace fs = std::filesystem;

namespace {

io::CameraCalibration FindCamera(const std::string& flight, const std::string& name) {
  const std::string chain = (fs::path(flight) / "camchain.yaml").string();
  if (!fs::exists(chain)) throw InputError(chain + ": missing; the flight needs a Kalibr camchain");
  std::string names;
  for (const io::CameraCalibration& c : io::ReadCamchain(chain)) {
    if (c.name == name) return c;
    names += (names.empty() ? "" : ", ") + c.name;
  }
  throw InputError(chain + " has no " + name + " (cameras: " + names +
                   "); record the down-looking camera, or name another with --camera");
}

nlohmann::json PoseJson(const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.linear());
  const Eigen::Vector3d p = pose.translation();
  return {{"position_m", {p.x(), p.y(), p.z()}},
          {"orientation_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

void WriteMap(const std::string& path, const recon::TagMap& map, double size_m) {
  nlohmann::json j;
  j["family"] = "tag36h11";
  j["frame"] =
      "map: origin at the origin tag's centre, x along its x, z out of the floor (the tag's -z); "
      "tag frame as apriltag_pose (x right, y down in the tag image, z into the tag)";
  j["origin_tag"] = map.summary.origin_tag;
  j["tags"] = nlohmann::json::array();
  for (const recon::MappedTag& t : map.tags) {
    nlohmann::json e = PoseJson(t.map_from_tag);
    e["id"] = t.id;
    e["size_m"] = size_m;
    e["frames"] = t.observations;
    for (const Eigen::Vector3d& c : t.corners_in_map)
      e["corners_m"].push_back({c.x(), c.y(), c.z()});
    j["tags"].push_back(e);
  }
  io::WriteJsonFile(path, j);
}

void WriteCovariances(const std::string& path, const std::vector<recon::TagFramePose>& poses,
                      std::int64_t shift_ns) {
  std::ofstream out(path);
  out << "#timestamp [ns]";
  const char* axes[] = {"x", "y", "z", "rx", "ry", "rz"};
  for (const char* a : axes) {
    for (const char* b : axes) out << ",cov_" << a << "_" << b;
  }
  out << "\n" << std::setprecision(9);
  for (const recon::TagFramePose& p : poses) {
    out << p.t_ns + shift_ns;
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 6; ++c) out << "," << p.covariance(r, c);
    }
    out << "\n";
  }
  if (!out) throw IoError(path + ": cannot write");
}

}  // namespace

std::string TagsOptions::Check() const {
  if (flight_dir.empty()) return "no flight folder given";
  if (out_dir.empty()) return "no output folder given";
  if (camera.empty()) return "no camera given";
  if (std::string e = detector.Check(); !e.empty()) return e;
  return map.Check();
}

TagsSummary RunTags(const TagsOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const io::CameraCalibration cam = FindCamera(o.flight_dir, o.camera);
  const fs::path dir = fs::path(o.flight_dir) / "mav0" / o.camera;
  const std::string place = "mav0/" + o.camera + "/data.csv";
  if (!fs::exists(dir / "data.csv")) throw InputError((dir / "data.csv").string() + ": missing");
  const io::FrameIndexContents contents =
      io::ReadFrameIndexTolerant((dir / "data.csv").string(), (dir / "data").string(), place);
  const io::FrameIndex& index = contents.index;
  if (index.size() == 0) throw InputError((dir / "data.csv").string() + ": no frames");

  TagsSummary s;
  s.first_frame = index.frames().front().file;
  s.last_frame = index.frames().back().file;
  const auto t0 = SteadyClock::now();
  const recon::TagDetector detector(o.detector);
  std::vector<recon::TagFrame> frames(index.size());
  for (std::size_t i = 0; i < index.size(); ++i) {
    const cv::Mat grey = cv::imread(index.PathOf(i), cv::IMREAD_GRAYSCALE);
    if (grey.empty()) throw IoError(index.PathOf(i) + ": cannot decode image");
    frames[i].t_ns = index.frames()[i].t_ns;
    frames[i].tags = detector.Detect(grey);
    ReportProgress(o.progress, {"detecting", i + 1, index.size()});
  }
  s.seconds_detection = SecondsSince(t0);
  const std::string tried = std::to_string(index.size()) + " frames of mav0/" + o.camera + " (" +
                            s.first_frame + " ... " + s.last_frame + ")";
  if (std::none_of(frames.begin(), frames.end(), [](const auto& f) { return !f.tags.empty(); })) {
    throw InputError("no tag36h11 tag detected in any of the " + tried);
  }
  recon::TagMapOptions map_options = o.map;
  map_options.body_from_cam = cam.cam_from_body.inverse();
  map_options.progress = o.progress;
  const auto t1 = SteadyClock::now();
  const recon::TagMap map = recon::BuildTagMap(frames, cam.camera, map_options);
  s.seconds_map = SecondsSince(t1);
  s.map = map.summary;

  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) throw IoError(o.out_dir + ": cannot create: " + ec.message());
  const fs::path out(o.out_dir);
  WriteMap((out / "tags.json").string(), map, o.map.tag_size_m);
  const auto shift_ns = static_cast<std::int64_t>(std::llround(cam.timeshift_cam_imu_s * 1e9));
  std::vector<io::StampedPose> poses;
  for (const recon::TagFramePose& p : map.poses)
    poses.push_back({p.t_ns + shift_ns, p.map_from_body});
  io::WriteEurocPoses((out / "camera_poses.csv").string(), io::Trajectory(std::move(poses)));
  WriteCovariances((out / "camera_poses_cov.csv").string(), map.poses, shift_ns);

  const recon::TagMapSummary& m = map.summary;
  std::vector<std::int64_t> lost;  // frames with no pose, in the poses' (IMU) time
  std::size_t next = 0;
  for (const recon::TagFrame& f : frames) {
    if (next < map.poses.size() && map.poses[next].t_ns == f.t_ns) {
      ++next;
    } else {
      lost.push_back(f.t_ns + shift_ns);
    }
  }
  io::WriteJsonFile((out / "summary.json").string(), {{"camera", o.camera},
                                                      {"tag_family", "tag36h11"},
                                                      {"tag_size_m", o.map.tag_size_m},
                                                      {"origin_tag", m.origin_tag},
                                                      {"frames", m.frames},
                                                      {"frames_with_tags", m.frames_with_tags},
                                                      {"frames_posed", m.frames_posed},
                                                      {"frames_without_pose_ns", lost},
                                                      {"tags", m.tags},
                                                      {"unplaced_tags", m.unplaced_tags},
                                                      {"keyframes", m.keyframes},
                                                      {"keyframe_observations", m.observations},
                                                      {"bundle_adjustment",
                                                       {{"initial_rms_px", m.initial_rms_px},
                                                        {"final_rms_px", m.final_rms_px},
                                                        {"iterations", m.iterations},
                                                        {"solver", m.solver_report}}},
                                                      {"frame_median_rms_px", m.frame_rms_px},
                                                      {"seconds_detection", s.seconds_detection},
                                                      {"seconds_map", s.seconds_map}});
  return s;
}

}  // namespace flue::pipeline
