#include "tests/support/defect_match.h"

#include <algorithm>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

namespace flue::io::testing {
namespace {

struct Box {
  double u0, u1, v0, v1;
  bool Overlaps(const pipeline::WallCandidate& c, double slack) const {
    return c.u_min <= u1 + slack && c.u_max >= u0 - slack && c.v_min <= v1 + slack &&
           c.v_max >= v0 - slack;
  }
};

}  // namespace

std::string DefectRecall::Table() const {
  std::string out;
  char line[200];
  for (const auto& [type, n] : by_type) {
    std::snprintf(line, sizeof line, "  %-14s %d / %d found\n", type.c_str(), n.first, n.second);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "  recall %.1f %% (%d / %d); %d of %d suggestions false: %.2f per 10 m^2\n",
                100 * Recall(), found, total, false_candidates, candidates, false_per_10m2);
  return out + line;
}

DefectRecall MatchSuggestions(const std::vector<pipeline::WallCandidate>& found,
                              const std::string& defects_json, double wall_area_m2,
                              double slack_m) {
  std::ifstream in(defects_json);
  const nlohmann::json defects = nlohmann::json::parse(in);
  std::vector<Box> boxes;
  DefectRecall r;
  for (const nlohmann::json& d : defects.at("defects")) {
    const std::string type = d.at("type");
    Box b{};
    if (type == "crack") {
      const double w = d.at("width_mm").get<double>() / 1000;
      b = {1e300, -1e300, 1e300, -1e300};
      for (const nlohmann::json& q : d.at("polyline_uv_m")) {
        b.u0 = std::min(b.u0, q[0].get<double>() - w);
        b.u1 = std::max(b.u1, q[0].get<double>() + w);
        b.v0 = std::min(b.v0, q[1].get<double>() - w);
        b.v1 = std::max(b.v1, q[1].get<double>() + w);
      }
    } else {
      const double u = d.at("u_m"), v = d.at("v_m"), w = d.at("size_m")[0], h = d.at("size_m")[1];
      b = {u - w / 2, u + w / 2, v - h / 2, v + h / 2};
    }
    boxes.push_back(b);
    const bool hit = std::any_of(found.begin(), found.end(), [&](const pipeline::WallCandidate& c) {
      return b.Overlaps(c, slack_m);
    });
    auto& n = r.by_type[type];
    ++n.second;
    ++r.total;
    if (hit) {
      ++n.first;
      ++r.found;
    } else {
      r.missed_ids.push_back(d.at("id"));
    }
  }
  r.candidates = static_cast<int>(found.size());
  for (const pipeline::WallCandidate& c : found)
    if (std::none_of(boxes.begin(), boxes.end(),
                     [&](const Box& b) { return b.Overlaps(c, slack_m); }))
      ++r.false_candidates;
  r.false_per_10m2 = wall_area_m2 > 0 ? 10 * r.false_candidates / wall_area_m2 : 0;
  return r;
}

}  // namespace flue::io::testing
