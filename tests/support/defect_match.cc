#include "tests/support/defect_match.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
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

namespace {

// Truth as `wall` has it: a defect's (u, v) offset from its centre's, moved
// to where its world centre unwraps on the wall's axis; none: as written.
struct TruthFrame {
  const WallImageGrid* wall = nullptr;
  std::function<bool(double, double)> seen;
};

DefectRecall Match(const std::vector<pipeline::WallCandidate>& found,
                   const std::string& defects_json, double wall_area_m2, double slack_m,
                   const TruthFrame& frame) {
  std::ifstream in(defects_json);
  const nlohmann::json defects = nlohmann::json::parse(in);
  std::vector<Box> boxes;
  DefectRecall r;
  for (const nlohmann::json& d : defects.at("defects")) {
    const std::string type = d.at("type");
    double du = 0, dv = 0;
    if (frame.wall) {
      const auto& p = d.at("position_m");
      const Eigen::Vector3d world(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      const Eigen::Vector3d c = frame.wall->axis.ChimneyFromWorld() * world;
      double theta = std::atan2(c.y(), c.x());
      if (theta < 0) theta += 2 * M_PI;
      const double u = theta * frame.wall->axis.RadiusAt(c.z()), v = c.z();
      if (frame.seen && !frame.seen(u, v)) continue;
      du = u - d.at("u_m").get<double>();
      dv = v - d.at("v_m").get<double>();
    }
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
    b = {b.u0 + du, b.u1 + du, b.v0 + dv, b.v1 + dv};
    if (std::getenv("FLUE_MATCH_VERBOSE"))
      std::printf("    truth %d %-13s u %.2f-%.2f v %.2f-%.2f\n", d.at("id").get<int>(), type.c_str(),
                  b.u0, b.u1, b.v0, b.v1);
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

}  // namespace

DefectRecall MatchSuggestions(const std::vector<pipeline::WallCandidate>& found,
                              const std::string& defects_json, double wall_area_m2,
                              double slack_m) {
  return Match(found, defects_json, wall_area_m2, slack_m, {});
}

DefectRecall MatchSuggestionsOnWall(const std::vector<pipeline::WallCandidate>& found,
                                    const std::string& defects_json, const WallImageGrid& wall,
                                    const std::function<bool(double u, double v)>& seen,
                                    double seen_area_m2, double slack_m) {
  return Match(found, defects_json, seen_area_m2, slack_m, {&wall, seen});
}

}  // namespace flue::io::testing
