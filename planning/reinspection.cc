#include "planning/reinspection.h"

#include <cmath>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::plan {

namespace {

std::string Where(const Eigen::Vector3d& p) {
  std::string text = "(";
  for (int i = 0; i < 3; ++i) {
    text += io::FormatDouble(std::round(p[i] * 1000) / 1000);
    text += i < 2 ? ", " : ") m";
  }
  return text;
}

// Inward unit normal of the wall at the direction of p, and the wall's radius there.
std::pair<Eigen::Vector2d, double> WallAt(const io::ChimneyGeometry& c, const Eigen::Vector2d& xy,
                                          double z) {
  const double a = c.InRadius(z);
  if (c.section == io::ChimneySection::kRound) return {-xy.normalized(), a};
  const double theta = std::atan2(xy.y(), xy.x());
  const double centre = std::round(theta / (M_PI / 4)) * (M_PI / 4);
  const Eigen::Vector2d n(std::cos(centre), std::sin(centre));
  return {-n, a / std::cos(theta - centre)};
}

// Least distance from a point inside the section to its wall.
double ClearanceM(const io::ChimneyGeometry& c, const Eigen::Vector3d& p) {
  const double a = c.InRadius(p.z());
  const Eigen::Vector2d xy = p.head<2>();
  if (c.section == io::ChimneySection::kRound) return a - xy.norm();
  double worst = 1e9;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector2d n(std::cos(k * M_PI / 4), std::sin(k * M_PI / 4));
    worst = std::min(worst, a - xy.dot(n));
  }
  return worst;
}

double AngleBetween(double a, double b) { return std::abs(std::remainder(a - b, 2 * M_PI)); }

}  // namespace

std::string ReinspectionOptions::Check() const {
  if (std::string e = chimney.Check(); !e.empty()) return e;
  if (!(standoff_m > 0 && safety_margin_m >= 0 && wall_tolerance_m > 0)) {
    return "standoff must be positive, margin and wall tolerance not negative";
  }
  if (!(hover_s >= 0 && speed_mps > 0 && yaw_rate_deg_s > 0))
    return "speed and yaw rate must be positive";
  if (ClearanceM(chimney, start_m) < safety_margin_m) {
    return "the start " + Where(start_m) + " is closer to the wall than the safety margin";
  }
  if (landing_m && ClearanceM(chimney, *landing_m) < safety_margin_m) {
    return "the landing spot " + Where(*landing_m) +
           " is closer to the wall than the safety margin";
  }
  return {};
}

InspectionPose PoseFor(const DefectTarget& d, const ReinspectionOptions& o) {
  const std::string name = "defect " + std::to_string(d.id) + " at " + Where(d.position_m);
  const Eigen::Vector2d xy = d.position_m.head<2>();
  if (!d.position_m.allFinite() || d.position_m.z() < 0 || d.position_m.z() > o.chimney.height_m ||
      xy.norm() < 1e-6) {
    throw InputError(name + " is outside the chimney (height 0 to " +
                     io::FormatDouble(o.chimney.height_m) + " m)");
  }
  const auto [normal, wall_radius] = WallAt(o.chimney, xy, d.position_m.z());
  if (std::abs(xy.norm() - wall_radius) > o.wall_tolerance_m) {
    throw InputError(name + " is not on the wall: it lies " +
                     io::FormatDouble(std::round(xy.norm() * 1000) / 1000) +
                     " m from the axis, the wall " +
                     io::FormatDouble(std::round(wall_radius * 1000) / 1000) + " m");
  }
  InspectionPose pose;
  pose.defect_id = d.id;
  if (d.view_position_m) {
    if (!d.view_position_m->allFinite() || !std::isfinite(d.view_yaw_rad))
      throw InputError("the chosen view of " + name + " is not a finite pose");
    pose.position_m = *d.view_position_m;
    pose.yaw_rad = d.view_yaw_rad;
  } else {
    pose.position_m = d.position_m + o.standoff_m * Eigen::Vector3d(normal.x(), normal.y(), 0);
    pose.yaw_rad = std::atan2(-normal.y(), -normal.x());  // facing the wall
  }
  const double clearance = ClearanceM(o.chimney, pose.position_m);
  if (clearance < o.safety_margin_m) {
    throw InputError("the pose for " + name + " at " + Where(pose.position_m) + " is " +
                     io::FormatDouble(std::round(clearance * 100) / 100) +
                     " m from the wall, less than the " + io::FormatDouble(o.safety_margin_m) +
                     " m safety margin (" +
                     (d.view_position_m ? "choose another view" : "reduce --standoff") + ")");
  }
  return pose;
}

double LegTimeS(const InspectionPose& a, const InspectionPose& b, const ReinspectionOptions& o) {
  const double fly = (a.position_m - b.position_m).norm() / o.speed_mps;
  const double turn = AngleBetween(a.yaw_rad, b.yaw_rad) * 180 / M_PI / o.yaw_rate_deg_s;
  return std::max(fly, turn);
}

ReinspectionPlan PlanReinspection(const std::vector<DefectTarget>& defects,
                                  const ReinspectionOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (defects.empty()) throw InputError("no defects to reinspect");
  if (defects.size() > kMaxReinspectionDefects)
    throw InputError(std::to_string(defects.size()) + " defects to reinspect; one plan takes at " +
                     "most " + std::to_string(kMaxReinspectionDefects) +
                     " (choose fewer, e.g. by --min-severity)");
  std::vector<InspectionPose> nodes(1);
  nodes[0].position_m = o.start_m;
  nodes[0].yaw_rad = o.start_yaw_rad;
  for (const DefectTarget& d : defects) nodes.push_back(PoseFor(d, o));
  InspectionPose end = nodes[0];
  if (o.landing_m) end.position_m = *o.landing_m;
  const auto n = static_cast<int>(nodes.size());
  Eigen::MatrixXd cost(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      // The return edge goes to the landing spot when there is one.
      cost(i, j) = i == j ? 0 : LegTimeS(nodes[i], j == 0 ? end : nodes[j], o);
    }
  }
  const TspSummary order = SolveTsp(cost, o.tsp);
  ReinspectionPlan plan;
  for (std::size_t k = 1; k < order.tour.size(); ++k) plan.poses.push_back(nodes[order.tour[k]]);
  plan.flight_time_s = order.cost + o.hover_s * static_cast<double>(defects.size());
  plan.optimal = order.optimal;
  plan.method = order.method;
  return plan;
}

}  // namespace flue::plan
