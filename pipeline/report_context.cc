// flue report: the flight and the reconstruction at a glance, the coverage
// map, and the reinspection mission.

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/json_file.h"
#include "io/tiled_tiff_reader.h"
#include "pipeline/mission_files.h"
#include "pipeline/project.h"
#include "pipeline/report_parts.h"
#include "planning/reinspection.h"

namespace flue::pipeline {
namespace fs = std::filesystem;

void AddProblem(ReportSummary& summary, nlohmann::json& problems, const std::string& what) {
  summary.problems.push_back(what);
  problems.push_back(what);
}

std::string WriteReportImage(const ReportInputs& in, const std::string& name,
                             const cv::Mat& image) {
  std::string relative = "img/" + name;
  const std::string path = (fs::path(in.out_dir) / relative).string();
  const bool jpeg = fs::path(name).extension() == ".jpg";
  const std::vector<int> params =
      jpeg ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 88} : std::vector<int>{};
  if (!cv::imwrite(path, image, params)) throw IoError(path + ": cannot write");
  return relative;
}

namespace {

// A flue fast summary.json beside the poses: its accuracy figures.
nlohmann::json ReconstructionFigures(const std::map<std::string, std::string>& inputs) {
  nlohmann::json figures = nlohmann::json::object();
  if (!inputs.contains("poses")) return figures;
  const fs::path summary = fs::path(inputs.at("poses")).parent_path() / "summary.json";
  if (!fs::exists(summary)) return figures;
  try {
    const nlohmann::json s = io::ReadJsonFile(summary.string());
    if (s.contains("observations")) figures["observations"] = s["observations"];
    if (s.contains("ate_m")) figures["ate_m"] = s["ate_m"];
    if (s.contains("keyframes")) figures["keyframes"] = s["keyframes"];
    figures["file"] = summary.string();
  } catch (const Error&) {
    // Not a summary the report can read: its figures are left out.
  }
  return figures;
}

}  // namespace

nlohmann::json FlightJson(const ReportInputs& in, const io::ProjectDatabase& db) {
  nlohmann::json j;
  const auto inputs = db.Inputs();
  for (const auto& [name, path] : inputs)
    j["inputs"][name] = {{"path", path}, {"exists", fs::exists(path)}};
  if (in.flight) {
    const io::Dataset& f = *in.flight;
    std::int64_t first = 0, last = 0;
    std::size_t frames = 0;
    for (const io::CameraStream& c : f.cameras) {
      frames += c.frames.size();
      for (const io::FrameRecord& r : c.frames.frames()) {
        if (first == 0 || r.t_ns < first) first = r.t_ns;
        last = std::max(last, r.t_ns);
      }
    }
    j["flight"] = {{"cameras", f.cameras.size()},
                   {"frames", frames},
                   {"poses", f.trajectory.size()},
                   {"duration_s", (last - first) * 1e-9},
                   // Unix time when the stamps look like one (after 2001), else a clock of its own.
                   {"start_unix_s", first > 1'000'000'000'000'000'000 ? first * 1e-9 : 0.0}};
  } else {
    j["flight_problem"] = in.flight_problem;
  }
  j["jobs"] = nlohmann::json::array();
  for (const io::JobRecord& job : db.Jobs()) {
    nlohmann::json stages = nlohmann::json::array();
    for (const io::StageRecord& s : db.Stages(job.id))
      stages.push_back({{"name", s.name}, {"status", s.status}, {"seconds", s.seconds}});
    j["jobs"].push_back({{"id", job.id},
                         {"kind", job.kind},
                         {"status", job.status},
                         {"started_unix_s", job.started_unix_s},
                         {"finished_unix_s", job.finished_unix_s},
                         {"stages", stages}});
  }
  j["reconstruction"] = ReconstructionFigures(inputs);
  return j;
}

nlohmann::json CoverageJson(const ReportInputs& in) {
  if (!in.wall) return {{"problem", "the project names no wall"}};
  const std::string tif = (fs::path(in.wall->folder) / "deviation_mm.tif").string();
  if (!fs::exists(tif)) return {{"problem", tif + " is missing: no coverage map"}};
  io::TiledTiffReader reader(tif);
  int level = 0;  // the coarsest that is still 600 px wide
  while (level + 1 < reader.levels() && reader.LevelSize(level + 1).width >= 600) ++level;
  const cv::Size size = reader.LevelSize(level);
  const cv::Mat values = reader.ReadRegion(level, cv::Rect(cv::Point(0, 0), size));
  cv::Mat map(size, CV_8UC3);
  std::size_t seen = 0;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const bool wall = std::isfinite(values.at<float>(y, x));
      seen += wall;
      map.at<cv::Vec3b>(y, x) = wall ? cv::Vec3b(120, 190, 60) : cv::Vec3b(70, 70, 70);
    }
  }
  const double total = static_cast<double>(size.area());
  return {{"image", WriteReportImage(in, "coverage.png", map)},
          {"seen_fraction", seen / total},
          {"masked_fraction", 1 - seen / total},
          {"legend", "green: wall seen and reconstructed; grey: no wall (not seen, or masked)"}};
}

nlohmann::json MissionJson(const ReportInputs& in, const std::vector<io::DefectRecord>& defects) {
  if (!in.wall) return {{"problem", "the project names no wall: no reinspection can be planned"}};
  std::vector<io::DefectRecord> on_wall;
  for (const io::DefectRecord& d : defects) {
    const Eigen::Vector2d px = in.wall->ImageAt({d.u_m, d.v_m});
    if (px.x() >= 0 && px.y() >= 0 && px.x() < in.wall->width_px && px.y() < in.wall->height_px)
      on_wall.push_back(d);
  }
  if (on_wall.empty()) return {{"problem", "no defect on the wall: nothing to reinspect"}};
  try {
    plan::ReinspectionOptions o;
    o.chimney = ChimneyFromWall(*in.wall, io::ChimneySection::kRound);
    const plan::ReinspectionPlan plan = plan::PlanReinspection(DefectTargets(*in.wall, on_wall), o);
    plan::MissionFrame frame;
    plan::MissionFrameText{}.ApplyTo(frame);
    WriteReinspection((fs::path(in.out_dir) / "mission").string(), plan, o, frame);
    nlohmann::json j = ToJson(plan);
    j["files"] = {"mission/reinspect.plan", "mission/reinspection.json"};
    j["standoff_m"] = o.standoff_m;
    j["hover_s"] = o.hover_s;
    return j;
  } catch (const InputError& e) {
    return {{"problem", std::string("no reinspection: ") + e.what()}};
  }
}

}  // namespace flue::pipeline
