#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "io/wall_file.h"
#include "pipeline/suggest_job.h"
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

// How the wall is unwrapped: at 2 mm a pixel on the true axis, or on one
// off it as a reconstruction's fit is (the truth then moved into its frame).
struct Unwrap {
  double mm_per_px = 2;
  double mesh_spacing_m = 0.003;  // of the true wall's mesh (`flue simulate`'s: 0.01)
  Eigen::Vector3d base_offset{0, 0, 0};
  Eigen::Vector3d axis{0, 0, 1};
  double radius_offset_m = 0, taper = 0;
};

// The simulator's true wall of `preset` (z in [z0, z1]), unwrapped, scanned
// for suggestions, matched against its defects.
TrueWall ScanTrueWall(const std::string& preset, int seed, double z0, double z1,
                      const std::string& dir, const Unwrap& unwrap = {}) {
  sim::ChimneyParams params = sim::PresetParams(preset);
  params.z_min_m = z0;
  params.z_max_m = z1;
  const sim::Chimney chimney(params,
                             sim::GenerateDefects(params, 9, static_cast<std::uint64_t>(seed)));
  sim::WriteDefectsJson(dir + "/defects.json", chimney);
  WallOrthoimageOptions o;
  o.mm_per_px = unwrap.mm_per_px;
  o.deep_zoom = false;
  o.axis = io::testing::TrueAxis(chimney.MeanRadius((z0 + z1) / 2));
  o.axis->base += unwrap.base_offset;
  o.axis->axis = unwrap.axis.normalized();
  o.axis->radius_m += unwrap.radius_offset_m;
  o.axis->taper = unwrap.taper;
  RenderWallOrthoimage(sim::WallMesh(chimney, unwrap.mesh_spacing_m, {}), dir + "/wall", o);
  TrueWall t;
  t.found = SuggestDefects(dir + "/wall", {}, &t.summary);
  const double area =
      t.summary.width_px * t.summary.height_px * 1e-6 * unwrap.mm_per_px * unwrap.mm_per_px;
  t.recall = io::testing::MatchSuggestionsOnWall(t.found, dir + "/defects.json",
                                                 io::ReadWallFile(dir + "/wall"), {}, area);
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

// A ladder (rails, rungs 0.3 m apart) on the true wall as `flue simulate`
// meshes it (1 cm grid), unwrapped on an axis off the true one by what a fit
// of the fast mesh was off (the demo's flight: 3 cm, 0.09 degrees, a cone 4 cm
// wider at the base): the rungs' sides unwrap as deep recesses beside them,
// and a mask of the rungs alone let 92 of them through on the demo's 15 m wall.
TEST(SuggestDefects, ALadderOnAFittedAxisIsNotProposed) {
  io::testing::TempDir dir;
  Unwrap fitted;
  fitted.mm_per_px = 4;
  fitted.mesh_spacing_m = 0.01;
  fitted.base_offset = {0.010, -0.027, -0.12};
  fitted.axis = {-0.00125, -0.00098, 1};
  fitted.radius_offset_m = 0.044;
  fitted.taper = -0.0055;
  const TrueWall t = ScanTrueWall("industrial", 1, 4, 10, dir.path().string(), fitted);
  EXPECT_GE(t.recall.Recall(), 0.95);
  EXPECT_LE(t.recall.false_per_10m2, 1.0);
}

}  // namespace
}  // namespace flue::pipeline
