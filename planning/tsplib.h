#pragma once

// TSPLIB 95 problem files (Reinelt's format), as far as flue needs them to check
// its solver against published optima: TYPE TSP, EDGE_WEIGHT_TYPE EUC_2D, EUC_3D,
// MAN_2D, MAN_3D, MAX_2D, MAX_3D, CEIL_2D, GEO, ATT or EXPLICIT (FULL_MATRIX and
// the UPPER/LOWER, ROW/COL, with or without DIAG forms). Distances are rounded as
// the format defines them (nint for EUC_2D, the truncated geographical distance
// for GEO), so tour lengths compare with the published ones. Every keyword and
// section the format defines is read or skipped (DISPLAY_DATA_SECTION, DEPOT_,
// DEMAND_, EDGE_DATA_, FIXED_EDGES_, TOUR_SECTION hold nothing a tour needs); the
// specification part must come before the data and name each keyword once.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace flue::plan {

// Limits of what ReadTsplib takes: the distances are a dense n x n matrix
// (800 MB at the node limit), and a weight or coordinate beyond the value
// limit could make a tour's length overflow.
inline constexpr int kMaxTsplibNodes = 10000;
inline constexpr double kMaxTsplibValue = 1e12;

struct TsplibProblem {
  std::string name;
  std::string edge_weight_type;
  Eigen::MatrixXd distances;  // node i of the file is row i - 1
};

// Throws flue::InputError naming the file, line and what is wrong.
TsplibProblem ReadTsplib(const std::string& path);

// TSPLIB TOUR file (1-based node numbers, -1, EOF).
void WriteTsplibTour(const std::string& path, const std::string& name, const std::vector<int>& tour,
                     double length);

}  // namespace flue::plan
