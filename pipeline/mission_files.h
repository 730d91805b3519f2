#pragma once

// The files of a planned mission, shared by `flue plan` and flue-review's
// missions panel:
//   coverage:      OUT/flight_NN.plan (QGroundControl, one per battery) and OUT/coverage.json
//   reinspection:  OUT/reinspect.plan and OUT/reinspection.json (order, poses, flight time)

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "planning/clearance.h"
#include "planning/coverage.h"
#include "planning/mission_builder.h"
#include "planning/reinspection.h"

namespace flue::pipeline {

// The clearance every mission is checked for (planning/clearance.h) and reports in its
// JSON ("clearance": least distance of the vehicle's body to the wall, per flight).
struct ClearanceCheck {
  double vehicle_radius_m = 0;               // the body's radius (the vehicle profile's footprint)
  double required_m = 0;                     // the stated clearance to keep
  std::vector<Eigen::Vector3f> obstacles_m;  // what stands off the wall, chimney frame
};

struct ReinspectionFiles {
  std::string plan;     // reinspect.plan
  std::string summary;  // reinspection.json
  plan::ClearanceReport clearance;
};

// Creates `out_dir`. flue::IoError when a file cannot be written.
ReinspectionFiles WriteReinspection(const std::string& out_dir, const plan::ReinspectionPlan& plan,
                                    const plan::ReinspectionOptions& options,
                                    const plan::MissionFrame& frame,
                                    const ClearanceCheck& check = {});
// Creates `out_dir`; returns the .plan files. flue::IoError as above. `clearance`, when
// given, receives each flight's report.
std::vector<std::string> WriteCoverage(const std::string& out_dir, const plan::CoveragePlan& plan,
                                       const plan::MissionFrame& frame,
                                       const ClearanceCheck& check = {},
                                       std::vector<plan::ClearanceReport>* clearance = nullptr);

// reinspection.json and coverage.json.
nlohmann::json ToJson(const plan::ReinspectionPlan& plan);
nlohmann::json ToJson(const plan::CoveragePlan& plan);
nlohmann::json ToJson(const plan::ClearanceReport& report);

}  // namespace flue::pipeline
