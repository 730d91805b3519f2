// flue_suggest_eval: defect suggestions on an unwrapped wall scored against
// the simulator's ground truth, for the issue-27 tables (wall source x preset
// x seed). Not a test: the tests call the same matcher on their own walls.
//
//   flue_suggest_eval WALL_DIR DEFECTS_JSON [--true-axis]
//
// A wall unwrapped on a fitted axis (the fast or dense mesh's) gets the truth
// moved into its frame by each defect's world position, and only defects
// whose centre the wall has data for count (seen: a finite deviation in the
// 5 x 5 cm around it); --true-axis: the wall is on the simulator's axis
// (`flue unwrap` of ground_truth/mesh.ply with the true axis), taken as is.

#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/core.hpp>

#include "io/error.h"
#include "io/tiled_tiff_reader.h"
#include "io/wall_file.h"
#include "pipeline/suggest_job.h"
#include "tests/support/defect_match.h"

int main(int argc, char** argv) {
  using namespace flue;
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s WALL_DIR DEFECTS_JSON [--true-axis]\n", argv[0]);
    return 2;
  }
  const std::string wall_dir = argv[1], truth = argv[2];
  const bool true_axis = argc > 3 && std::string(argv[3]) == "--true-axis";
  try {
    const io::WallImageGrid wall = io::ReadWallFile(wall_dir);
    // The data mask at about 1 cm a pixel (a pyramid level of the layer).
    io::TiledTiffReader layer(wall_dir + "/deviation_mm.tif");
    int level = 0;
    while (level + 1 < layer.levels() &&
           wall.mm_per_px * wall.width_px / layer.LevelSize(level + 1).width <= 10)
      ++level;
    const cv::Size size = layer.LevelSize(level);
    const cv::Mat dev = layer.ReadRegion(level, {0, 0, size.width, size.height});
    const double level_px = static_cast<double>(wall.width_px) / size.width;
    double seen_px = 0;
    for (int y = 0; y < dev.rows; ++y)
      for (int x = 0; x < dev.cols; ++x) seen_px += std::isfinite(dev.at<float>(y, x));
    const double seen_m2 = seen_px * std::pow(level_px * wall.mm_per_px / 1000, 2);
    const auto seen = [&](double u, double v) {
      const Eigen::Vector2d c = wall.ImageAt({u, v}) / level_px;
      const int r = std::max(1, static_cast<int>(std::lround(25 / (level_px * wall.mm_per_px))));
      int finite = 0, all = 0;
      for (int y = static_cast<int>(c.y()) - r; y <= static_cast<int>(c.y()) + r; ++y)
        for (int x = static_cast<int>(c.x()) - r; x <= static_cast<int>(c.x()) + r; ++x) {
          ++all;
          if (x >= 0 && y >= 0 && x < dev.cols && y < dev.rows)
            finite += std::isfinite(dev.at<float>(y, x));
        }
      return finite * 2 > all;
    };
    pipeline::SuggestSummary summary;
    const std::vector<pipeline::WallCandidate> found =
        pipeline::SuggestDefects(wall_dir, {}, &summary);
    const io::testing::DefectRecall r =
        true_axis ? io::testing::MatchSuggestions(found, truth, seen_m2)
                  : io::testing::MatchSuggestionsOnWall(found, truth, wall, seen, seen_m2);
    std::printf(
        "%s: %d x %d px at %.1f mm/px, %.1f m^2 with data, %zu blocks, %.1f s, residual "
        "sigma %.2f mm\n%s",
        wall_dir.c_str(), summary.width_px, summary.height_px, summary.mm_per_px, seen_m2,
        summary.blocks, summary.seconds, summary.residual_sigma_mm, r.Table().c_str());
    for (const pipeline::WallCandidate& c : found)
      std::printf("    found %-13s u %.2f-%.2f v %.2f-%.2f depth %+.1f mm %.1f sigma\n",
                  c.found.category.c_str(), c.u_min, c.u_max, c.v_min, c.v_max, c.found.depth_mm,
                  c.found.sigmas);
    std::string missed;
    for (const int id : r.missed_ids) missed.append(" ").append(std::to_string(id));
    std::printf("  missed:%s\n", missed.empty() ? " none" : missed.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flue_suggest_eval: %s\n", e.what());
    return 2;
  }
}
