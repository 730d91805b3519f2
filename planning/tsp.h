#pragma once

// Travelling-salesman order for reinspection poses: node 0 is the start; the
// tour visits every node once and returns to 0. Exact by Held-Karp dynamic
// programming up to TspOptions::exact_max_nodes nodes (O(2^n n^2)); beyond that
// iterated local search: nearest-neighbour start, 2-opt and Or-opt moves to a
// local optimum, double-bridge kicks from the best tour, restarts.
//
// The cost matrix may be asymmetric for the exact solver; the heuristic uses
// the symmetric part's moves but scores every tour with the full matrix.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/progress.h"

namespace flue::plan {

struct TspOptions {
  int exact_max_nodes = 16;  // Held-Karp up to this size; range [1, 20]
  int kicks = 0;             // double-bridge kicks per restart; 0 = 10 n
  int restarts = 2;          // independent runs of the heuristic, >= 1
  std::uint64_t seed = 1;    // the same seed gives the same tour
  // The heuristic stops improving after this many seconds and returns the best
  // tour found so far (TspSummary::time_limit_reached); > 0. Held-Karp is not
  // cut short: up to 20 nodes it ends in seconds.
  double time_limit_s = 30;
  ProgressCallback progress;  // stage "tsp"

  std::string Check() const;  // empty when usable
};

struct TspSummary {
  std::vector<int> tour;            // starts with 0; the return to 0 is implied
  double cost = 0;                  // including the return edge
  bool optimal = false;             // proven (Held-Karp)
  std::string method;               // "held-karp", "iterated-local-search", "trivial"
  bool time_limit_reached = false;  // the heuristic stopped at TspOptions::time_limit_s
  double seconds = 0;
};

// Throws flue::InputError for a non-square matrix, negative or non-finite costs,
// costs whose tour length would overflow, or invalid options.
TspSummary SolveTsp(const Eigen::MatrixXd& cost, const TspOptions& options = {});

// Cost of a closed tour (including the edge back to tour[0]).
double TourCost(const Eigen::MatrixXd& cost, const std::vector<int>& tour);

}  // namespace flue::plan
