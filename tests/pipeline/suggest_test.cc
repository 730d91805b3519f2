#include "pipeline/suggest_job.h"

#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "pipeline/wall_orthoimage.h"
#include "simulation/chimney.h"
#include "simulation/ground_truth.h"
#include "tests/support/defect_contrast.h"
#include "tests/support/defect_match.h"
#include "tests/support/flight_fixture.h"

namespace flue::pipeline {
namespace {

struct TrueWall {
  std::vector<WallCandidate> found;
  SuggestSummary summary;
  io::testing::DefectRecall recall;
};

// The simulator's true wall of `preset` (z in [z0, z1]), unwrapped at 2 mm a
// pixel on the true axis, scanned for suggestions, matched against its defects.
TrueWall ScanTrueWall(const std::string& preset, int seed, double z0, double z1,
                      const std::string& dir) {
  sim::ChimneyParams params = sim::PresetParams(preset);
  params.z_min_m = z0;
  params.z_max_m = z1;
  const sim::Chimney chimney(params, sim::GenerateDefects(params, 9, static_cast<std::uint64_t>(seed)));
  sim::WriteDefectsJson(dir + "/defects.json", chimney);
  WallOrthoimageOptions o;
  o.mm_per_px = 2;
  o.deep_zoom = false;
  o.axis = io::testing::TrueAxis(chimney.MeanRadius((z0 + z1) / 2));
  RenderWallOrthoimage(sim::WallMesh(chimney, 0.003, {}), dir + "/wall", o);
  TrueWall t;
  t.found = SuggestDefects(dir + "/wall", {}, &t.summary);
  const double area = t.summary.width_px * t.summary.height_px * 4e-6;
  t.recall = io::testing::MatchSuggestions(t.found, dir + "/defects.json", area);
  std::printf("%s seed %d: %zu blocks, residual sigma %.2f mm, %.1f s\n%s", preset.c_str(), seed,
              t.summary.blocks, t.summary.residual_sigma_mm, t.summary.seconds,
              t.recall.Table().c_str());
  for (const WallCandidate& c : t.found)
    std::printf("    %-13s u %.2f-%.2f v %.2f-%.2f depth %+.1f mm %.1f sigma score %.1f\n",
                c.found.category.c_str(), c.u_min, c.u_max, c.v_min, c.v_max, c.found.depth_mm,
                c.found.sigmas, c.found.score);
  return t;
}

TEST(SuggestDefects, FindsTheTrueDefectsOnTheMockup) {
  io::testing::TempDir dir;
  const TrueWall t = ScanTrueWall("mockup", 7, 0, 4.4, dir.path().string());
  EXPECT_GE(t.recall.Recall(), 0.95);
  EXPECT_LE(t.recall.false_per_10m2, 1.0);
}

TEST(SuggestDefects, FindsTheTrueDefectsOnTheIndustrialChimney) {
  io::testing::TempDir dir;
  const TrueWall t = ScanTrueWall("industrial", 3, 0, 3, dir.path().string());
  EXPECT_GE(t.recall.Recall(), 0.95);
  EXPECT_LE(t.recall.false_per_10m2, 1.0);
}

}  // namespace
}  // namespace flue::pipeline
