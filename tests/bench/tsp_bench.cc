// TSP solver speed and quality. Goals (missions issue): exact n = 16 in < 100 ms,
// n = 100 in < 200 ms within 2 % of optimal. Instances: random points (n = 16,
// exact), 100 points in convex position (optimum = the hull). Peer in the same
// run: nearest neighbour + plain 2-opt, the usual baseline.
//
//   build/tests/bench/flue_bench_tsp

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

#include "planning/tsp.h"

namespace {

using Clock = std::chrono::steady_clock;

Eigen::MatrixXd Distances(const std::vector<Eigen::Vector2d>& p) {
  const auto n = static_cast<int>(p.size());
  Eigen::MatrixXd d(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) d(i, j) = (p[i] - p[j]).norm();
  }
  return d;
}

// The peer: nearest neighbour, then 2-opt (full scan) to a local optimum.
double NearestNeighbourTwoOpt(const Eigen::MatrixXd& d) {
  const int n = static_cast<int>(d.rows());
  std::vector<int> t = {0};
  std::vector<bool> used(n, false);
  used[0] = true;
  while (static_cast<int>(t.size()) < n) {
    int best = -1;
    for (int k = 0; k < n; ++k) {
      if (!used[k] && (best < 0 || d(t.back(), k) < d(t.back(), best))) best = k;
    }
    used[best] = true;
    t.push_back(best);
  }
  for (bool improved = true; improved;) {
    improved = false;
    for (int i = 0; i < n - 1; ++i) {
      for (int j = i + 2; j < n; ++j) {
        const int a = t[i], b = t[i + 1], c = t[j], e = t[(j + 1) % n];
        if (a != e && d(a, c) + d(b, e) < d(a, b) + d(c, e) - 1e-12) {
          std::reverse(t.begin() + i + 1, t.begin() + j + 1);
          improved = true;
        }
      }
    }
  }
  return flue::plan::TourCost(d, t);
}

}  // namespace

int main() {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coord(0, 100);
  std::vector<Eigen::Vector2d> random16;
  for (int i = 0; i < 16; ++i) random16.emplace_back(coord(rng), coord(rng));
  const auto exact = flue::plan::SolveTsp(Distances(random16));
  std::printf("exact n=16 (%s): %.1f ms (goal < 100 ms: %s), cost %.2f\n", exact.method.c_str(),
              exact.seconds * 1e3, exact.seconds < 0.1 ? "met" : "MISSED", exact.cost);

  std::vector<Eigen::Vector2d> convex;
  const int n = 100;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n + 0.3 * std::sin(7.0 * i) / n;
    convex.emplace_back(100 * std::cos(a), 60 * std::sin(a));
  }
  double hull = 0;
  for (int i = 0; i < n; ++i) hull += (convex[i] - convex[(i + 1) % n]).norm();
  std::shuffle(convex.begin() + 1, convex.end(), rng);
  std::vector<Eigen::Vector2d> random100;
  for (int i = 0; i < n; ++i) random100.emplace_back(coord(rng), coord(rng));
  for (const auto& [name, points] :
       {std::pair{"convex n=100", convex}, std::pair{"random n=100", random100}}) {
    const Eigen::MatrixXd d = Distances(points);
    const auto s = flue::plan::SolveTsp(d);
    const auto start = Clock::now();
    const double peer = NearestNeighbourTwoOpt(d);
    const double peer_ms = std::chrono::duration<double>(Clock::now() - start).count() * 1e3;
    std::printf("%s: %.1f ms (goal < 200 ms: %s), cost %.2f", name, s.seconds * 1e3,
                s.seconds < 0.2 ? "met" : "MISSED", s.cost);
    if (std::string(name).rfind("convex", 0) == 0)
      std::printf(", optimum %.2f (+%.2f %%)", hull, 100 * (s.cost / hull - 1));
    std::printf("; peer NN+2-opt %.2f in %.1f ms, flue/peer cost %.3f\n", peer, peer_ms,
                s.cost / peer);
  }
  return 0;
}
