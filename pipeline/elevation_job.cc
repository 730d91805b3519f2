#include "pipeline/elevation_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/elevation_grid.h"
#include "io/error.h"
#include "io/frame_index.h"
#include "io/json_file.h"
#include "io/kalibr.h"
#include "io/pose_file.h"

namespace flue::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kMaxPoseGapNs = 500'000'000;  // 0.5 s

io::CameraCalibration FindCamera(const std::string& flight, const std::string& name) {
  const std::string chain = (fs::path(flight) / "camchain.yaml").string();
  if (!fs::exists(chain)) throw InputError(chain + ": missing; the flight needs a Kalibr camchain");
  std::string names;
  for (const io::CameraCalibration& c : io::ReadCamchain(chain)) {
    if (c.name == name) {
      if (!c.has_cam_from_body)
        throw InputError(chain + ": " + name + " has no T_cam_imu; its poses are unknown");
      return c;
    }
    names += (names.empty() ? "" : ", ") + c.name;
  }
  throw InputError(chain + " has no " + name + " (cameras: " + names +
                   "); record the down-looking camera, or name another with --camera");
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Turbo colours from the lowest to the highest measured height, north (+y) up.
void WriteColouredPng(const std::string& path, const io::ElevationGrid& g) {
  float lo = std::numeric_limits<float>::max(), hi = -lo;
  for (const float h : g.height_m) {
    if (std::isfinite(h)) {
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
  }
  cv::Mat grey(g.height, g.width, CV_8U, cv::Scalar(0)),
      mask(g.height, g.width, CV_8U, cv::Scalar(0));
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const float h = g.height_m[g.Index(i, j)];
      if (!std::isfinite(h)) continue;
      const float a = hi > lo ? (h - lo) / (hi - lo) : 0.5f;
      grey.at<std::uint8_t>(g.height - 1 - j, i) = static_cast<std::uint8_t>(std::lround(a * 255));
      mask.at<std::uint8_t>(g.height - 1 - j, i) = 255;
    }
  }
  cv::Mat colour, out(g.height, g.width, CV_8UC3, cv::Scalar::all(0));
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  colour.copyTo(out, mask);
  if (!cv::imwrite(path, out)) throw IoError(path + ": cannot write image");
}

void WriteTimings(const std::string& path, const std::vector<recon::ElevationFrameTiming>& rows) {
  std::ofstream out(path);
  out << "t_ns,reference,used,seeds,searched,matched,converged,filter_ms,fused,fused_blocks,"
         "regularization_ms,elevation_ms,octree_ms,resolution_m,total_ms\n";
  for (const recon::ElevationFrameTiming& r : rows) {
    out << r.t_ns << ',' << r.reference << ',' << r.filter.used << ',' << r.filter.seeds << ','
        << r.filter.searched << ',' << r.filter.matched << ',' << r.filter.converged << ','
        << r.filter.seconds * 1e3 << ',' << r.fused << ',' << r.fused_blocks << ','
        << r.regularization_s * 1e3 << ',' << r.elevation_s * 1e3 << ',' << r.octree_s * 1e3 << ','
        << r.resolution_m << ',' << r.total_s * 1e3 << '\n';
  }
  if (!out) throw IoError(path + ": cannot write");
}

}  // namespace

std::string ElevationOptions::Check() const {
  if (flight_dir.empty()) return "no flight folder given";
  if (out_dir.empty()) return "no output folder given";
  if (camera.empty()) return "no camera given";
  return mapper.Check();
}

ElevationSummary RunElevation(const ElevationOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const auto start = std::chrono::steady_clock::now();
  const io::CameraCalibration cam = FindCamera(o.flight_dir, o.camera);
  const fs::path dir = fs::path(o.flight_dir) / "mav0" / o.camera;
  if (!fs::exists(dir / "data.csv")) throw InputError((dir / "data.csv").string() + ": missing");
  const io::FrameIndex index =
      io::ReadFrameIndexTolerant((dir / "data.csv").string(), (dir / "data").string(),
                                 "mav0/" + o.camera + "/data.csv")
          .index;
  if (index.size() == 0) throw InputError((dir / "data.csv").string() + ": no frames");
  const std::string poses_path =
      o.poses.empty() ? (fs::path(o.flight_dir) / "poses.csv").string() : o.poses;
  if (!fs::exists(poses_path))
    throw InputError(poses_path + ": missing; give the vehicle's poses with --poses");
  const io::Trajectory trajectory = io::ReadPoseFile(poses_path);
  const Eigen::Isometry3d body_from_cam = cam.cam_from_body.inverse();

  ElevationSummary s;
  recon::ElevationMapper mapper(cam.camera, o.mapper);
  std::vector<recon::ElevationFrameTiming> rows;
  for (std::size_t i = 0; i < index.size(); ++i) {
    ReportProgress(o.progress, {"elevation", i, index.size()});
    const std::int64_t t_ns = index.frames()[i].t_ns;
    const io::PoseSample pose = trajectory.At(t_ns, kMaxPoseGapNs);
    ++s.frames;
    if (pose.status != io::PoseLookup::kOk) {
      ++s.frames_without_pose;
      continue;
    }
    const cv::Mat grey = cv::imread(index.PathOf(i), cv::IMREAD_GRAYSCALE);
    if (grey.empty()) throw IoError(index.PathOf(i) + ": cannot decode image");
    if (grey.cols != cam.camera.width() || grey.rows != cam.camera.height())
      throw InputError(index.PathOf(i) + ": " + std::to_string(grey.cols) + "x" +
                       std::to_string(grey.rows) + ", but the calibration of " + o.camera + " is " +
                       std::to_string(cam.camera.width()) + "x" +
                       std::to_string(cam.camera.height()));
    rows.push_back(mapper.AddFrame(t_ns, grey, pose.world_from_body * body_from_cam));
  }
  if (rows.empty()) throw InputError(poses_path + ": no frame of " + o.camera + " has a pose");
  recon::ElevationFrameTiming last = mapper.Finish();
  last.t_ns = rows.back().t_ns;
  rows.push_back(last);
  ReportProgress(o.progress, {"elevation", index.size(), index.size()});

  std::vector<double> filter_ms, reg_ms, elev_ms, octree_ms;
  for (const recon::ElevationFrameTiming& r : rows) {
    if (r.filter.used) filter_ms.push_back(r.filter.seconds * 1e3);
    if (r.fused) {
      ++s.fused;
      reg_ms.push_back(r.regularization_s * 1e3);
      elev_ms.push_back(r.elevation_s * 1e3);
      octree_ms.push_back(r.octree_s * 1e3);
    }
  }
  s.references = mapper.references();
  s.filter_ms_median = Median(filter_ms);
  s.filter_ms_max = filter_ms.empty() ? 0 : *std::max_element(filter_ms.begin(), filter_ms.end());
  s.regularization_ms_median = Median(reg_ms);
  s.elevation_ms_median = Median(elev_ms);
  s.octree_ms_median = Median(octree_ms);
  const io::ElevationGrid grid = mapper.map().ToGrid();
  s.measured_cells = grid.MeasuredCount();
  s.cells = grid.height_m.size();
  s.cell_m = grid.cell_m;

  const nlohmann::json extra = {{"source", "flue elevation " + o.flight_dir},
                                {"method", "forster2015"},
                                {"camera", o.camera},
                                {"poses", poses_path}};
  io::WriteElevationGrid(o.out_dir, grid, extra.dump());
  const fs::path out(o.out_dir);
  WriteColouredPng((out / "elevation.png").string(), grid);
  WriteTimings((out / "timings.csv").string(), rows);
  if (const recon::OccupancyOctree* octree = mapper.octree()) {
    const io::ElevationGrid resampled =
        octree->ToElevationGrid(grid.width, grid.height, grid.cell_m, grid.origin_m);
    s.octree_measured_cells = resampled.MeasuredCount();
    nlohmann::json octree_extra = extra;
    octree_extra["method"] = "octree2024";
    octree_extra["leaf_m"] = o.mapper.octree_options.leaf_m;
    io::WriteElevationGrid((out / "octree").string(), resampled, octree_extra.dump());
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  io::WriteJsonFile((out / "summary.json").string(),
                    {{"frames", s.frames},
                     {"frames_without_pose", s.frames_without_pose},
                     {"references", s.references},
                     {"fused_depth_maps", s.fused},
                     {"cells", s.cells},
                     {"measured_cells", s.measured_cells},
                     {"cell_m", s.cell_m},
                     {"filter_ms_median", s.filter_ms_median},
                     {"filter_ms_max", s.filter_ms_max},
                     {"regularization_ms_median", s.regularization_ms_median},
                     {"elevation_ms_median", s.elevation_ms_median},
                     {"octree_ms_median", s.octree_ms_median},
                     {"octree_measured_cells", s.octree_measured_cells},
                     {"seconds", s.seconds}});
  return s;
}

}  // namespace flue::pipeline
