#pragma once

// The pieces of `flue report` (report_job.h), shared by its files: what the
// report works from, and the sections of its data.js each file writes.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "io/deep_zoom.h"
#include "io/project_db.h"
#include "io/wall_file.h"
#include "pipeline/report_job.h"

namespace flue::pipeline {

struct ReportInputs {
  const ReportOptions* options = nullptr;
  std::string out_dir;
  std::optional<io::WallImageGrid> wall;   // none: the project names none, or it is unreadable
  std::optional<io::DeepZoomInfo> colour;  // the wall's own pyramids
  std::optional<io::DeepZoomInfo> deviation;
  std::optional<io::Dataset> flight;  // with poses; none: said in flight_problem
  std::string flight_problem;
};

// Says `what` in the report's problems (and the summary's).
void AddProblem(ReportSummary& summary, nlohmann::json& problems, const std::string& what);

// Each defect: position (u, v, theta, height, wall pixels), size, depth from the
// deviation layer, the wall crop (img/defect_ID.jpg) and the source image crops;
// a defect off the wall or a missing image is said in its "problems".
nlohmann::json DefectsJson(const ReportInputs& in, const std::vector<io::DefectRecord>& defects,
                           ReportSummary& summary);

// The reinspection of the defects on the wall: order, poses, flight time
// (mission/reinspect.plan, reinspection.json); {"problem": ...} when none can be planned.
nlohmann::json MissionJson(const ReportInputs& in, const std::vector<io::DefectRecord>& defects);

// The flight, the jobs and the reconstruction's figures; the coverage map
// (img/coverage.png: seen against no wall, from the deviation layer).
nlohmann::json FlightJson(const ReportInputs& in, const io::ProjectDatabase& db);
nlohmann::json CoverageJson(const ReportInputs& in);

// Writes `image` as OUT/img/NAME (JPEG by the name); the path relative to OUT.
std::string WriteReportImage(const ReportInputs& in, const std::string& name, const cv::Mat& image);

}  // namespace flue::pipeline
