#pragma once

// The files of a planned mission, shared by `flue plan` and flue-review's
// missions panel:
//   coverage:      OUT/flight_NN.plan (QGroundControl, one per battery) and OUT/coverage.json
//   reinspection:  OUT/reinspect.plan and OUT/reinspection.json (order, poses, flight time)

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "planning/coverage.h"
#include "planning/mission_builder.h"
#include "planning/reinspection.h"

namespace flue::pipeline {

struct ReinspectionFiles {
  std::string plan;     // reinspect.plan
  std::string summary;  // reinspection.json
};

// Creates `out_dir`. flue::IoError when a file cannot be written.
ReinspectionFiles WriteReinspection(const std::string& out_dir, const plan::ReinspectionPlan& plan,
                                    const plan::ReinspectionOptions& options,
                                    const plan::MissionFrame& frame);
// Creates `out_dir`; returns the .plan files. flue::IoError as above.
std::vector<std::string> WriteCoverage(const std::string& out_dir, const plan::CoveragePlan& plan,
                                       const plan::MissionFrame& frame);

// reinspection.json and coverage.json.
nlohmann::json ToJson(const plan::ReinspectionPlan& plan);
nlohmann::json ToJson(const plan::CoveragePlan& plan);

}  // namespace flue::pipeline
