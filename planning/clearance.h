#pragma once

// How close a planned flight comes to the chimney's wall: along each straight segment of its
// path (planning/mission_builder.h's CoveragePath, ReinspectionPath), the least distance from
// the vehicle's body (a sphere of vehicle_radius_m about its centre) to the modelled wall,
// sampled every 2 cm. Round section: the cone's inscribed circle at each height; octagonal:
// the panels' inscribed circle, which lies inside the panels (a lower bound). What stands off
// the wall (a ladder, brackets, a cable) comes in as obstacle points in the chimney frame
// (the fast mesh's vertices, the map points): the clearance is then the least of the wall's
// and the nearest point's distance, less the vehicle's radius.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/chimney_geometry.h"

namespace flue::plan {

struct ClearanceReport {
  double min_clearance_m = 0;      // over the whole path (negative: the body hits the wall)
  int worst_segment = -1;          // index of the segment where it is least
  std::vector<double> segments_m;  // per segment, path[k] -> path[k + 1]
  double required_m = 0;           // the stated clearance the plan had to keep
  bool kept = false;               // min_clearance_m >= required_m
  bool obstacle_nearest = false;   // the least clearance is to an obstacle point, not the wall
};

// flue::InputError for a bad chimney or a negative radius.
ClearanceReport WallClearance(const io::ChimneyGeometry& chimney,
                              const std::vector<Eigen::Vector3d>& path_m, double vehicle_radius_m,
                              double required_m,
                              const std::vector<Eigen::Vector3f>& obstacles_m = {});

}  // namespace flue::plan
