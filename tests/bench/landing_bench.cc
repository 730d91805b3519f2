// Landing-spot speed on a 100 x 100 cell map (issue 25's goal: <= 1 ms), both methods, on a
// measured-looking chimney floor (the simulator's truth at 5 cm, 5 mm noise, 5 % unmeasured).
// Peer in the same run: Forster's cost summed cell by cell over the footprint and the
// farthest safe cell found by brute force (the straightforward reading of the paper).
// Published: Forster et al. 2015, 268 ms for 10,000 cells (phone CPU); the 2024 shift-box
// detection 0.47 s per detection (its whole map stage).
//
//   build/tests/bench/flue_bench_landing

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "planning/landing_spot.h"
#include "simulation/floor_scene.h"

namespace {

using Clock = std::chrono::steady_clock;

flue::io::ElevationGrid MeasuredFloor() {
  flue::sim::FloorSceneOptions so;
  so.clutter = 2;
  const flue::sim::FloorScene scene(so, 42);
  flue::io::ElevationGrid g = scene.TrueHeightMap(0.05);  // 100 x 100
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0, 0.005f);
  std::uniform_real_distribution<float> u(0, 1);
  for (std::size_t k = 0; k < g.height_m.size(); ++k) {
    float& h = g.height_m[k];
    if (!std::isfinite(h) || u(rng) < 0.05f) {
      h = std::numeric_limits<float>::quiet_NaN();
      g.variance_m2[k] = h;
    } else {
      h += noise(rng);
      g.variance_m2[k] = 2.5e-5f;
    }
  }
  return g;
}

// The peer: C(i, j) by a loop over the footprint's cells, then the farthest safe cell from
// every unsafe one by brute force.
Eigen::Vector2i NaiveForster(const flue::io::ElevationGrid& g, double radius_m, double tol_m) {
  const int reach = static_cast<int>(radius_m / g.cell_m);
  std::vector<std::uint8_t> safe(g.height_m.size(), 0);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const float h0 = g.height_m[g.Index(i, j)];
      if (std::isnan(h0)) continue;
      double c = 0;
      int n = 0;
      bool ok = true;
      for (int b = -reach; b <= reach && ok; ++b) {
        for (int a = -reach; a <= reach; ++a) {
          if (a * a + b * b > reach * reach) continue;
          if (!g.Contains(i + a, j + b)) {
            ok = false;
            break;
          }
          const float h = g.height_m[g.Index(i + a, j + b)];
          if (std::isnan(h)) continue;
          c += (h - h0) * (h - h0);
          ++n;
        }
      }
      safe[g.Index(i, j)] = ok && n > 0 && c < n * 0.25 * tol_m * tol_m ? 1 : 0;
    }
  }
  std::vector<Eigen::Vector2i> unsafe;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (!safe[g.Index(i, j)]) unsafe.emplace_back(i, j);
    }
  }
  Eigen::Vector2i best(-1, -1);
  int best_d = -1;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (!safe[g.Index(i, j)]) continue;
      int d = std::min({i + 1, j + 1, g.width - i, g.height - j});
      d *= d;
      for (const auto& u : unsafe) d = std::min(d, (u - Eigen::Vector2i(i, j)).squaredNorm());
      if (d > best_d) best_d = d, best = {i, j};
    }
  }
  return best;
}

template <typename F>
double MedianMs(int runs, F&& f) {
  std::vector<double> ms;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

int main() {
  const flue::io::ElevationGrid map = MeasuredFloor();
  std::printf("landing spot on %dx%d cells (%.0f cm), r = 0.25 m, %zu measured\n", map.width,
              map.height, 100 * map.cell_m, map.MeasuredCount());
  flue::plan::LandingOptions o;
  double forster_ms = 0, shiftbox_ms = 0;
  for (const auto method :
       {flue::plan::LandingMethod::kForster, flue::plan::LandingMethod::kShiftBox,
        flue::plan::LandingMethod::kPlane}) {
    o.method = method;
    flue::plan::LandingResult r;
    const double ms = MedianMs(50, [&] { r = flue::plan::FindLandingSpot(map, o); });
    if (method == flue::plan::LandingMethod::kForster) forster_ms = ms;
    if (method == flue::plan::LandingMethod::kShiftBox) shiftbox_ms = ms;
    std::printf("  %-9s %7.3f ms (goal <= 1 ms)  spot %s (%d, %d)\n",
                flue::plan::LandingMethodName(method).c_str(), ms, r.found ? "at" : "none",
                r.cell.x(), r.cell.y());
  }
  Eigen::Vector2i naive;
  const double naive_ms = MedianMs(5, [&] { naive = NaiveForster(map, 0.25, 0.03); });
  std::printf("  peer: naive Forster %7.3f ms, spot (%d, %d): ours %.0fx faster\n", naive_ms,
              naive.x(), naive.y(), naive_ms / forster_ms);
  std::printf(
      "  published: Forster 2015 268 ms / 10,000 cells (phone CPU): ours %.0fx; "
      "2024 shift-box 470 ms per detection: ours %.0fx\n",
      268 / forster_ms, 470 / shiftbox_ms);
  return 0;
}
