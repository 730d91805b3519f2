// flue_fast_eval: the output of `flue fast` on a simulated flight scored
// against the simulator's ground truth, for issue 26's "accuracy unchanged or
// better" (the tests score their own maps with the same metric):
//   ATE:          RMSE of the refined keyframe body positions (trajectory.tum)
//                 against ground_truth/trajectory.csv, Horn-aligned, no scale;
//   mesh mean:    mean radial distance of mesh.ply's vertices (aligned by the
//                 same transform) from the true wall, millimetres;
//   completeness: of the true wall points a keyframe saw in both images within
//                 2.5 m, the fraction within 3 cm of the mesh's surface.
//
//   flue_fast_eval FLIGHT FAST_DIR [--preset mockup|industrial|white] [--mesh FILE]
//
// --mesh scores another mesh in the fast map's frame instead (e.g. `flue dense
// --from-fast`'s dense/meshed-flue.ply, or a dense job given trajectory.tum).
//
// The preset is read from FLIGHT/summary.json (written by `flue simulate`)
// unless given.

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "io/error.h"
#include "io/mesh.h"
#include "io/pose_file.h"
#include "reconstruction/trajectory_error.h"
#include "tests/support/wall_truth.h"

int main(int argc, char** argv) {
  using namespace flue;
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s FLIGHT FAST_DIR [--preset NAME] [--mesh FILE]\n", argv[0]);
    return 2;
  }
  const std::string flight_dir = argv[1], fast_dir = argv[2];
  std::string preset, mesh_path = fast_dir + "/mesh.ply";
  for (int i = 3; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--preset") preset = argv[i + 1];
    if (std::string(argv[i]) == "--mesh") mesh_path = argv[i + 1];
  }
  try {
    if (preset.empty()) {
      std::ifstream in(flight_dir + "/summary.json");
      if (!in) throw InputError(flight_dir + "/summary.json: not found; give --preset");
      preset = nlohmann::json::parse(in).at("preset").get<std::string>();
    }
    io::DatasetOptions d;
    d.root = flight_dir;
    const io::Dataset flight = io::LoadDataset(d);
    const auto rig = flight.Rig();
    if (!rig) throw InputError(flight_dir + ": no stereo rig");
    const io::Trajectory truth = io::ReadPoseFile(flight_dir + "/ground_truth/trajectory.csv");
    const io::Trajectory refined = io::ReadPoseFile(fast_dir + "/trajectory.tum");
    const io::testing::TruthAlignment aligned = io::testing::AlignToTruth(
        refined, truth, flight.cameras[0].calibration.cam_from_body.inverse());
    const recon::TrajectoryError& ate = aligned.ate;
    const std::vector<Eigen::Isometry3d>& true_world_from_cam0 = aligned.true_world_from_cam0;
    io::Mesh mesh = io::ReadPly(mesh_path);
    io::DropNonFiniteVertices(mesh);
    const io::testing::WallAccuracy wall = io::testing::PresetWallAccuracy(
        preset, mesh, ate.truth_from_estimate, *rig, true_world_from_cam0);
    std::printf(
        "%s (%s): %zu keyframes, ATE %.2f mm; mesh %zu vertices, mean %.2f mm from the true "
        "wall, %.2f %% of %zu seen samples within 3 cm (%.2f %% of a vertex)\n",
        mesh_path.c_str(), preset.c_str(), ate.poses, 1000 * ate.rmse_m, mesh.vertices.size(),
        wall.mean_mm, 100 * wall.completeness, wall.seen, 100 * wall.completeness_at_vertices);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
