#include "pipeline/mission_files.h"

#include <cstdio>
#include <filesystem>

#include "io/error.h"
#include "io/json_file.h"
#include "io/mission.h"

namespace flue::pipeline {
namespace fs = std::filesystem;
namespace {

void CreateFolder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir + ": cannot create: " + ec.message());
}

}  // namespace

ReinspectionFiles WriteReinspection(const std::string& out_dir, const plan::ReinspectionPlan& plan,
                                    const plan::ReinspectionOptions& options,
                                    const plan::MissionFrame& frame, const ClearanceCheck& check) {
  CreateFolder(out_dir);
  const fs::path out(out_dir);
  ReinspectionFiles files{
      (out / "reinspect.plan").string(), (out / "reinspection.json").string(), {}};
  io::WriteQgcPlan(files.plan, plan::ReinspectionMission(plan, options, frame));
  files.clearance =
      plan::WallClearance(options.chimney, plan::ReinspectionPath(plan, options, frame),
                          check.vehicle_radius_m, check.required_m, check.obstacles_m);
  nlohmann::json j = ToJson(plan);
  j["clearance"] = ToJson(files.clearance);
  if (frame.landing_m)
    j["landing_m"] = {frame.landing_m->x(), frame.landing_m->y(), frame.landing_m->z()};
  io::WriteJsonFile(files.summary, j);
  return files;
}

std::vector<std::string> WriteCoverage(const std::string& out_dir, const plan::CoveragePlan& plan,
                                       const plan::MissionFrame& frame, const ClearanceCheck& check,
                                       std::vector<plan::ClearanceReport>* clearance) {
  CreateFolder(out_dir);
  std::vector<std::string> plans;
  nlohmann::json j = ToJson(plan);
  for (std::size_t i = 0; i < plan.flights.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "flight_%02zu.plan", i + 1);
    plans.push_back((fs::path(out_dir) / name).string());
    io::WriteQgcPlan(plans.back(), plan::CoverageMission(plan.flights[i], plan.speed_mps, frame));
    const plan::ClearanceReport report =
        plan::WallClearance(plan.chimney, plan::CoveragePath(plan.flights[i], frame),
                            check.vehicle_radius_m, check.required_m, check.obstacles_m);
    j["flights"][i]["clearance"] = ToJson(report);
    if (clearance) clearance->push_back(report);
  }
  if (frame.landing_m)
    j["landing_m"] = {frame.landing_m->x(), frame.landing_m->y(), frame.landing_m->z()};
  io::WriteJsonFile((fs::path(out_dir) / "coverage.json").string(), j);
  return plans;
}

nlohmann::json ToJson(const plan::ReinspectionPlan& plan) {
  nlohmann::json j = {
      {"flight_time_s", plan.flight_time_s}, {"optimal", plan.optimal}, {"method", plan.method}};
  for (const plan::InspectionPose& p : plan.poses) {
    j["poses"].push_back({{"defect_id", p.defect_id},
                          {"position_m", {p.position_m.x(), p.position_m.y(), p.position_m.z()}},
                          {"yaw_rad", p.yaw_rad}});
  }
  return j;
}

nlohmann::json ToJson(const plan::ClearanceReport& r) {
  return {{"min_m", r.min_clearance_m},
          {"worst_segment", r.worst_segment},
          {"required_m", r.required_m},
          {"kept", r.kept},
          {"nearest", r.obstacle_nearest ? "obstacle point" : "wall"},
          {"what",
           "least distance of the vehicle's body to the modelled wall (and the obstacle "
           "points given) along the path"}};
}

nlohmann::json ToJson(const plan::CoveragePlan& plan) {
  nlohmann::json j = {
      {"speed_bound", plan.speed_bound},
      {"blur_px", plan.blur_px},
      {"yaw_rate_deg_s", plan.yaw_rate_deg_s},
      {"pitch_m", plan.pitch_m},
      {"footprint_along_m", plan.footprint_along_m},
      {"footprint_across_m", plan.footprint_across_m},
      {"speed_mps", plan.speed_mps},
      {"total_area_m2", plan.total_area_m2},
      {"total_time_s", plan.total_time_s},
      {"frame", "chimney: origin on the axis at the floor, z up; yaw from +x counter-clockwise"}};
  for (const plan::CoverageFlight& f : plan.flights) {
    nlohmann::json flight = {{"z_from_m", f.z_from_m},
                             {"z_to_m", f.z_to_m},
                             {"area_m2", f.area_m2},
                             {"duration_s", f.duration_s}};
    for (const plan::CoverageWaypoint& w : f.waypoints) {
      flight["waypoints"].push_back(
          {{"t_s", w.t_s},
           {"position_m", {w.position_m.x(), w.position_m.y(), w.position_m.z()}},
           {"yaw_rad", w.yaw_rad}});
    }
    j["flights"].push_back(flight);
  }
  return j;
}

}  // namespace flue::pipeline
