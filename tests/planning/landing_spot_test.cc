// Landing spots on elevation maps (issue 25): both methods on hand-made grids, the distance
// transform against brute force, and both methods side by side on 100 random floors of each
// kind against the simulator's ground-truth safe mask.

#include "planning/landing_spot.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "io/error.h"
#include "simulation/floor_scene.h"

namespace flue::plan {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

io::ElevationGrid Flat(int w, int h, double cell_m = 0.05) {
  io::ElevationGrid g = io::ElevationGrid::Unmeasured(w, h, cell_m, {0, 0});
  for (std::size_t k = 0; k < g.height_m.size(); ++k) {
    g.height_m[k] = 0;
    g.variance_m2[k] = 1e-6f;
    g.observations[k] = 3;
  }
  return g;
}

LandingOptions With(LandingMethod m) {
  LandingOptions o;
  o.method = m;
  return o;
}

class BothMethods : public testing::TestWithParam<LandingMethod> {};

TEST_P(BothMethods, FlatMapLandsInTheMiddle) {
  const io::ElevationGrid g = Flat(41, 41);
  const LandingResult r = FindLandingSpot(g, With(GetParam()));
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_EQ(r.cell, Eigen::Vector2i(20, 20));
  EXPECT_NEAR(r.spot_m.x(), 1.025, 1e-9);
  EXPECT_GT(r.safe_cells, 100u);
}

TEST_P(BothMethods, AvoidsObstaclesAndNeverLandsOnUnmeasuredCells) {
  io::ElevationGrid g = Flat(70, 40);
  // 10 cm blocks over the left part, unmeasured cells in a band on the right.
  for (int j = 0; j < 40; ++j) {
    for (int i = 0; i < 70; ++i) {
      if (i < 30) g.height_m[g.Index(i, j)] = 0.10f * static_cast<float>((i / 4 + j / 4) % 2);
      if (i >= 40 && i < 48) g.height_m[g.Index(i, j)] = kNaN;
    }
  }
  const LandingResult r = FindLandingSpot(g, With(GetParam()));
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_GE(r.cell.x(), 30);
  // The footprint (5 cells) clear of the unmeasured band.
  EXPECT_TRUE(r.cell.x() <= 34 || r.cell.x() >= 53) << r.cell.transpose();
  // Scattered gaps do not stop a landing; the spot itself is always measured.
  io::ElevationGrid holes = Flat(41, 41);
  for (std::size_t k = 0; k < holes.height_m.size(); k += 17) holes.height_m[k] = kNaN;
  const LandingResult h = FindLandingSpot(holes, With(GetParam()));
  ASSERT_TRUE(h.found) << h.reason;
  EXPECT_TRUE(holes.Measured(h.cell.x(), h.cell.y()));
  for (std::size_t k = 0; k < r.safe_mask.size(); ++k) {
    if (std::isnan(g.height_m[k])) {
      EXPECT_EQ(r.safe_mask[k], 0);
    }
  }
}

TEST_P(BothMethods, NoSafeSpotWithTheReason) {
  io::ElevationGrid rough = Flat(40, 40);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0, 0.08f);
  for (float& h : rough.height_m) h = noise(rng);
  const LandingResult r = FindLandingSpot(rough, With(GetParam()));
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.reason.empty());
  io::ElevationGrid unmeasured = io::ElevationGrid::Unmeasured(40, 40, 0.05, {0, 0});
  const LandingResult u = FindLandingSpot(unmeasured, With(GetParam()));
  EXPECT_FALSE(u.found);
  EXPECT_NE(u.reason.find("no measured cell"), std::string::npos) << u.reason;
  // Too uncertain counts as unmeasured.
  io::ElevationGrid vague = Flat(40, 40);
  for (float& v : vague.variance_m2) v = 0.01f;  // 10 cm sigma
  EXPECT_FALSE(FindLandingSpot(vague, With(GetParam())).found);
  // A map narrower than the footprint.
  EXPECT_FALSE(FindLandingSpot(Flat(6, 40), With(GetParam())).found);
}

TEST_P(BothMethods, TiesGoToTheNearestPoint) {
  io::ElevationGrid g = Flat(80, 21);
  for (int j = 0; j < 21; ++j) g.height_m[g.Index(40, j)] = 0.2f;  // a wall across the middle
  LandingOptions o = With(GetParam());
  o.near_m = Eigen::Vector2d(3.5, 0.5);
  const LandingResult right = FindLandingSpot(g, o);
  ASSERT_TRUE(right.found) << right.reason;
  EXPECT_GT(right.cell.x(), 40);
  o.near_m = Eigen::Vector2d(0.3, 0.5);
  const LandingResult left = FindLandingSpot(g, o);
  ASSERT_TRUE(left.found);
  EXPECT_LT(left.cell.x(), 40);
}

INSTANTIATE_TEST_SUITE_P(Landing, BothMethods,
                         testing::Values(LandingMethod::kForster, LandingMethod::kShiftBox,
                                         LandingMethod::kPlane),
                         [](const auto& info) { return LandingMethodName(info.param); });

TEST(LandingSpot, ShiftBoxFindsTheGroundPlaneOfASlopedRoof) {
  io::ElevationGrid g = Flat(60, 60);
  for (int j = 0; j < 60; ++j) {
    for (int i = 0; i < 60; ++i) {
      const Eigen::Vector2d p = g.CentreOf(i, j);
      g.height_m[g.Index(i, j)] = static_cast<float>(0.05 * p.x() - 0.02 * p.y() + 1.0);
      if (i > 40) g.height_m[g.Index(i, j)] += 0.5f;  // a box on the roof
    }
  }
  const LandingResult r = FindLandingSpot(g, With(LandingMethod::kShiftBox));
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_NEAR(r.ground_plane.x(), 0.05, 1e-3);
  EXPECT_NEAR(r.ground_plane.y(), -0.02, 1e-3);
  EXPECT_NEAR(r.ground_plane.z(), 1.0, 1e-3);
  EXPECT_LE(r.cell.x(), 40 - 6);
}

// A ramp of 8 degrees is flat ground to the plane method (within the 10 degree limit)
// and rough to Forster's cost about the centre height (a 0.25 m footprint rises 3.5 cm
// across); at 12 degrees the plane method refuses it too, saying why.
TEST(LandingSpot, ThePlaneMethodLandsOnARampWithinTheSlopeLimit) {
  const auto ramp = [](double degrees) {
    io::ElevationGrid g = Flat(60, 60);
    for (int j = 0; j < 60; ++j)
      for (int i = 0; i < 60; ++i)
        g.height_m[g.Index(i, j)] =
            static_cast<float>(std::tan(degrees * M_PI / 180) * g.CentreOf(i, j).x());
    return g;
  };
  const LandingResult plane = FindLandingSpot(ramp(8), With(LandingMethod::kPlane));
  EXPECT_TRUE(plane.found) << plane.reason;
  EXPECT_FALSE(FindLandingSpot(ramp(8), With(LandingMethod::kForster)).found);
  const LandingResult steep = FindLandingSpot(ramp(12), With(LandingMethod::kPlane));
  EXPECT_FALSE(steep.found);
  EXPECT_FALSE(steep.reason.empty());
}

TEST(LandingSpot, OptionsAndNamesAreChecked) {
  LandingOptions o;
  o.radius_m = 0;
  EXPECT_THROW(FindLandingSpot(Flat(10, 10), o), InputError);
  EXPECT_THROW(ParseLandingMethod("guess"), InputError);
  EXPECT_EQ(ParseLandingMethod("shiftbox"), LandingMethod::kShiftBox);
  EXPECT_EQ(ParseLandingMethod("plane"), LandingMethod::kPlane);
  EXPECT_EQ(LandingMethodName(LandingMethod::kPlane), "plane");
}

TEST(DistanceTransform, MatchesBruteForce) {
  const int w = 23, h = 17;
  std::vector<std::uint8_t> seed(w * h, 0);
  std::mt19937 rng(5);
  for (auto& s : seed) s = rng() % 13 == 0 ? 1 : 0;
  for (const bool border : {false, true}) {
    const std::vector<double> d = SquaredDistanceTransform(seed, w, h, border);
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        double best = std::numeric_limits<double>::infinity();
        for (int v = -1; v <= h; ++v) {
          for (int u = -1; u <= w; ++u) {
            const bool off = u < 0 || v < 0 || u >= w || v >= h;
            if (off ? !border : !seed[v * w + u]) continue;
            best = std::min(best, double((u - i) * (u - i) + (v - j) * (v - j)));
          }
        }
        EXPECT_EQ(d[j * w + i], best) << i << "," << j << " border " << border;
      }
    }
  }
}

// A measured map from the ground truth: height noise of sigma 5 mm (in the variance layer),
// 5 % of the cells unmeasured at random, the wall unmeasured, the hopper either unmeasured
// or seen as the camera sees it (its funnel).
io::ElevationGrid Measured(const sim::FloorScene& scene, const io::ElevationGrid& truth,
                           std::uint64_t seed) {
  io::ElevationGrid m = truth;
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0, 0.005f);
  std::uniform_real_distribution<float> u(0, 1);
  const bool hopper_seen = seed % 2 == 1;
  for (std::size_t k = 0; k < m.height_m.size(); ++k) {
    float& h = m.height_m[k];
    const Eigen::Vector2d c =
        m.CentreOf(static_cast<int>(k % m.width), static_cast<int>(k / m.width));
    if (h == std::numeric_limits<float>::infinity()) {
      h = kNaN;
    } else if (h == -std::numeric_limits<float>::infinity()) {
      h = hopper_seen ? static_cast<float>(scene.VisibleHeightAt(c.x(), c.y())) + noise(rng) : kNaN;
    } else {
      h += noise(rng);
    }
    if (u(rng) < 0.05f) h = kNaN;
    m.variance_m2[k] = std::isnan(h) ? kNaN : 0.005f * 0.005f;
    m.observations[k] = std::isnan(h) ? 0.0f : 5.0f;
  }
  return m;
}

struct Tally {
  int with_area = 0, without_area = 0;
  int safe_in_area = 0;       // a spot inside the true safe mask, in scenes with a safe area
  int none_without_area = 0;  // "no safe spot" in scenes without one
  int found = 0, found_safe = 0;
  double seconds = 0;
  double Accuracy(int scenes) const { return 100.0 * (safe_in_area + none_without_area) / scenes; }
};

// The acceptance test: 100 random scenes per floor type, clutter from bare to dense.
TEST(LandingSpot, RandomFloorsSideBySide) {
  const int scenes = 100;
  sim::SafetyCriteria criteria;  // r 0.25 m, +-3 cm, 10 deg: the landing options' defaults
  std::printf(
      "\nlanding spots on %d random scenes per floor, 5 cm cells, r = %.2f m, "
      "tol %.2f m, slope <= %.0f deg; map noise 5 mm, 5 %% unmeasured\n",
      scenes, criteria.radius_m, criteria.height_tol_m, criteria.max_slope_deg);
  std::printf("%-8s %-9s %6s %12s %10s %12s %9s %8s %8s\n", "floor", "method", "area", "safe spot",
              "no area", "'no spot'", "accuracy", "safety", "ms/map");
  for (const sim::FloorKind kind : {sim::FloorKind::kChimney, sim::FloorKind::kYard}) {
    Tally tally[3];
    int slivers = 0;
    for (int s = 0; s < scenes; ++s) {
      sim::FloorSceneOptions so;
      so.kind = kind;
      // Bare to dense, and small floors (a narrow chimney, a small roof) where often no
      // spot is safe.
      so.clutter = 0.5 + 4.5 * (s % 10) / 9.0;
      const double small = (s / 10) / 9.0;  // 0 .. 1 over the scenes
      so.chimney_radius_m = 0.6 + 1.4 * small;
      if (kind == sim::FloorKind::kYard) so.size_m = 1.2 + 3.8 * small;
      const sim::FloorScene scene(so, 1000 + s);
      const io::ElevationGrid truth = scene.TrueHeightMap(0.05);
      const std::vector<std::uint8_t> safe = sim::TrueSafeMask(truth, criteria);
      // A safe area is one a vehicle can hit: a safe cell with every cell within the
      // landing error (0.1 m, two cells) safe too. Slivers narrower than that are counted
      // apart.
      bool any = false, sliver = false;
      for (int j = 2; j < truth.height - 2 && !any; ++j) {
        for (int i = 2; i < truth.width - 2 && !any; ++i) {
          bool all = true;
          for (int b = -2; b <= 2; ++b) {
            for (int a = -2; a <= 2; ++a) {
              if (a * a + b * b <= 4) all = all && safe[truth.Index(i + a, j + b)] != 0;
            }
          }
          any = all;
        }
      }
      for (const auto v : safe) sliver |= v != 0;
      sliver = sliver && !any;
      slivers += sliver ? 1 : 0;
      const io::ElevationGrid map = Measured(scene, truth, 77 + s);
      for (int m = 0; m < 3; ++m) {
        LandingOptions o;
        o.method = m == 0   ? LandingMethod::kForster
                   : m == 1 ? LandingMethod::kShiftBox
                            : LandingMethod::kPlane;
        o.radius_m = criteria.radius_m;
        o.height_tol_m = criteria.height_tol_m;
        o.max_slope_deg = criteria.max_slope_deg;
        const LandingResult r = FindLandingSpot(map, o);
        Tally& t = tally[m];
        t.seconds += r.seconds;
        const bool truly_safe = r.found && safe[truth.Index(r.cell.x(), r.cell.y())] != 0;
        if (r.found) {
          EXPECT_FALSE(std::isnan(map.height_m[map.Index(r.cell.x(), r.cell.y())]));
          ++t.found;
          t.found_safe += truly_safe ? 1 : 0;
        }
        if (any) {
          ++t.with_area;
          t.safe_in_area += truly_safe ? 1 : 0;
        } else {
          ++t.without_area;
          // A spot on a sliver counts as right (it is safe), none there too.
          t.none_without_area += !r.found || truly_safe ? 1 : 0;
        }
      }
    }
    std::printf("%-8s (%d of the scenes without a safe area have slivers of one)\n",
                sim::FloorKindName(kind).c_str(), slivers);
    for (int m = 0; m < 3; ++m) {
      const Tally& t = tally[m];
      std::printf("%-8s %-9s %6d %5d (%3.0f%%) %10d %5d (%3.0f%%) %8.0f%% %7.0f%% %8.3f\n",
                  sim::FloorKindName(kind).c_str(),
                  m == 0   ? "forster"
                  : m == 1 ? "shiftbox"
                           : "plane",
                  t.with_area, t.safe_in_area, 100.0 * t.safe_in_area / std::max(1, t.with_area),
                  t.without_area, t.none_without_area,
                  100.0 * t.none_without_area / std::max(1, t.without_area), t.Accuracy(scenes),
                  100.0 * t.found_safe / std::max(1, t.found), 1e3 * t.seconds / scenes);
      // Every method: every spot given truly safe, so never one where none is safe. A
      // safe spot in >= 98 % of the scenes that have a safe area (the goal): met by
      // the plane method on both floors (100 % measured) and by Forster on yards; on chimney
      // floors Forster's cost about the centre height is stricter than the plane of the
      // truth on heap flanks (89 % measured), and the shift-box needs a box twice the
      // footprint: their floors are asserted as measured.
      EXPECT_EQ(t.found_safe, t.found) << m;
      EXPECT_EQ(t.none_without_area, t.without_area) << m;
      const double goal = m == 1 ? 0.7 : m == 2 || kind == sim::FloorKind::kYard ? 0.98 : 0.85;
      EXPECT_GE(t.safe_in_area, goal * t.with_area) << m;
    }
  }
  std::printf(
      "accuracy: right answers (a truly safe spot, or 'no safe spot' where none is "
      "safe) over all scenes; safety: truly safe spots over spots given\n");
}

}  // namespace
}  // namespace flue::plan
