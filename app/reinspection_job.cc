#include "app/reinspection_job.h"

#include <filesystem>

#include <nlohmann/json.hpp>

#include "io/json_file.h"
#include "io/mission.h"

namespace flue::app {

ReinspectionFiles WriteReinspection(const std::string& out_dir, const plan::ReinspectionPlan& plan,
                                    const plan::ReinspectionOptions& options,
                                    const plan::MissionFrame& frame) {
  std::filesystem::create_directories(out_dir);
  const std::filesystem::path out(out_dir);
  ReinspectionFiles files{(out / "reinspect.plan").string(), (out / "reinspection.json").string()};
  io::WriteQgcPlan(files.plan, plan::ReinspectionMission(plan, options, frame));
  nlohmann::json j = {
      {"flight_time_s", plan.flight_time_s}, {"optimal", plan.optimal}, {"method", plan.method}};
  for (const plan::InspectionPose& p : plan.poses) {
    j["poses"].push_back({{"defect_id", p.defect_id},
                          {"position_m", {p.position_m.x(), p.position_m.y(), p.position_m.z()}},
                          {"yaw_rad", p.yaw_rad}});
  }
  io::WriteJsonFile(files.summary, j);
  return files;
}

}  // namespace flue::app
