#pragma once

// Writing a planned reinspection, shared by `flue plan reinspect` and
// flue-review's missions panel: OUT/reinspect.plan (QGroundControl) and
// OUT/reinspection.json (order, poses, flight time).

#include <string>

#include "planning/mission_builder.h"
#include "planning/reinspection.h"

namespace flue::app {

struct ReinspectionFiles {
  std::string plan;     // reinspect.plan
  std::string summary;  // reinspection.json
};

// Creates `out_dir`. flue::IoError when a file cannot be written.
ReinspectionFiles WriteReinspection(const std::string& out_dir, const plan::ReinspectionPlan& plan,
                                    const plan::ReinspectionOptions& options,
                                    const plan::MissionFrame& frame);

}  // namespace flue::app
