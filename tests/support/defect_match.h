#pragma once

// Precision and recall of defect suggestions against the simulator's
// ground-truth defects (defects.json), matched by overlap in (u, v):
//   a true defect's box: a region's size_m about (u_m, v_m); a crack's
//     polyline's bounds grown by its width;
//   found:  some suggestion's box overlaps the true box grown by `slack_m`;
//   false:  a suggestion that overlaps no true box so grown;
// per defect type, and false suggestions per 10 m^2 of `wall_area_m2`.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "io/wall_file.h"
#include "pipeline/suggest_job.h"

namespace flue::io::testing {

struct DefectRecall {
  std::map<std::string, std::pair<int, int>> by_type;  // type -> (found, total)
  int found = 0, total = 0, false_candidates = 0, candidates = 0;
  double false_per_10m2 = 0;
  std::vector<int> missed_ids;
  double Recall() const { return total > 0 ? static_cast<double>(found) / total : 1; }
  std::string Table() const;  // one line per type, then the totals
};

DefectRecall MatchSuggestions(const std::vector<pipeline::WallCandidate>& found,
                              const std::string& defects_json, double wall_area_m2,
                              double slack_m = 0.02);

// The same on a wall unwrapped on a fitted axis (a reconstructed mesh's):
// each true defect is moved into `wall`'s (u, v) by its world position
// (position_m), and only those whose centre the wall holds data for
// (`seen(u, v)` in the wall's frame) count; `seen_area_m2` is the wall's
// area with data, for the false rate.
DefectRecall MatchSuggestionsOnWall(const std::vector<pipeline::WallCandidate>& found,
                                    const std::string& defects_json, const WallImageGrid& wall,
                                    const std::function<bool(double u, double v)>& seen,
                                    double seen_area_m2, double slack_m = 0.02);

}  // namespace flue::io::testing
