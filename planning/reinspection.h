#pragma once

// Reinspection flight: one inspection pose per defect, at the standoff along the
// wall normal and facing the defect, each checked against the chimney with a
// safety margin; visited in the order that minimises flight time (a TSP from
// the start pose back to it, or on to a landing spot), hovering at each.
//
// Edge cost = max(distance / speed, yaw change / yaw rate): the vehicle turns
// while it flies. Straight legs stay inside the chimney whenever both ends do,
// because the section shrunk by the margin is convex.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/chimney_geometry.h"
#include "planning/tsp.h"

namespace flue::plan {

struct DefectTarget {
  DefectTarget() = default;
  DefectTarget(int id_, const Eigen::Vector3d& position) : id(id_), position_m(position) {}
  int id = 0;
  Eigen::Vector3d position_m{0, 0, 0};  // on the wall, chimney frame
  // The camera pose the operator chose (the pose of a source image, as in the
  // paper): flown as given instead of the standoff pose, after the same
  // safety check. Chimney frame; yaw of the camera axis from +x.
  std::optional<Eigen::Vector3d> view_position_m;
  double view_yaw_rad = 0;
};

// The most defects one reinspection plans: the visiting order is solved on a
// dense matrix (20,000 defects took 3.2 GB), and 2,000 hovers of 5 s are
// already longer than any battery.
inline constexpr std::size_t kMaxReinspectionDefects = 2000;

struct ReinspectionOptions {
  io::ChimneyGeometry chimney;
  double standoff_m = 1.5;        // camera to defect, along the wall normal
  double safety_margin_m = 0.6;   // least distance of a pose to any wall
  double wall_tolerance_m = 0.3;  // how far a defect may lie from the modelled wall
  double hover_s = 5;
  double speed_mps = 1.0;
  double yaw_rate_deg_s = 45;
  Eigen::Vector3d start_m{0, 0, 1};
  double start_yaw_rad = 0;
  std::optional<Eigen::Vector3d> landing_m;  // end there instead of at the start
  TspOptions tsp;

  std::string Check() const;
};

struct InspectionPose {
  int defect_id = 0;
  Eigen::Vector3d position_m{0, 0, 0};
  double yaw_rad = 0;  // camera axis heading, from +x counter-clockwise
};

struct ReinspectionPlan {
  std::vector<InspectionPose> poses;  // in visiting order
  double flight_time_s = 0;           // legs plus hovers
  bool optimal = false;               // the order is proven optimal
  std::string method;
};

// The pose that inspects one defect; throws flue::InputError naming the defect
// when it is not on the wall or its pose breaks the safety margin.
InspectionPose PoseFor(const DefectTarget& defect, const ReinspectionOptions& options);
// Time of the leg between two poses.
double LegTimeS(const InspectionPose& a, const InspectionPose& b,
                const ReinspectionOptions& options);

ReinspectionPlan PlanReinspection(const std::vector<DefectTarget>& defects,
                                  const ReinspectionOptions& options);

}  // namespace flue::plan
