#pragma once

// TSPLIB 95 problem files (Reinelt's format), as far as flue needs them to check
// its solver against published optima: TYPE TSP, EDGE_WEIGHT_TYPE EUC_2D, CEIL_2D,
// GEO or EXPLICIT (FULL_MATRIX, UPPER_ROW, LOWER_ROW, UPPER_DIAG_ROW,
// LOWER_DIAG_ROW). Distances are rounded as the format defines them (nint for
// EUC_2D, the truncated geographical distance for GEO), so tour lengths compare
// with the published ones.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace flue::plan {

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
