// Issue 26's dense-mesher bench: flue's height-field mesher (the dense job's
// flue_mesher stage, pipeline::MeshDensePoints) against COLMAP's
// poisson_mesher on the same fused points of a dense workspace, in one run:
// both times, their ratio, and both meshes' accuracy against the simulator's
// wall (mean radial distance of the vertices, mm; completeness: the seen wall
// within 3 cm), aligned to the truth by the poses the dense job was given.
//
//   flue_bench_dense_mesh FLIGHT WORKSPACE POSES [--preset P] [--cell M]
//                         [--smoothing M] [--poisson-depth 11] [--colmap colmap]
//                         [--min-support S] [--robust M] [--no-peer]
//
// FLIGHT is the simulated flight (its ground_truth/), WORKSPACE a `flue dense`
// workspace with dense/fused.ply, POSES the trajectory the job was given
// (e.g. `flue fast`'s trajectory.tum). The demo leaves all three:
//   flue_bench_dense_mesh build/sample build/sample_dense build/sample_fast/trajectory.tum
// Run by hand (COLMAP's Poisson at depth 11 takes minutes here), not in CI.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "io/error.h"
#include "io/mesh.h"
#include "io/pose_file.h"
#include "io/stopwatch.h"
#include "io/subprocess.h"
#include "pipeline/dense_mesh.h"
#include "reconstruction/trajectory_error.h"
#include "tests/support/wall_truth.h"

int main(int argc, char** argv) {
  using namespace flue;
  if (argc < 4) {
    std::fprintf(stderr,
                 "usage: %s FLIGHT WORKSPACE POSES [--preset P] [--cell M] [--smoothing M] "
                 "[--poisson-depth N] [--colmap PROGRAM]\n",
                 argv[0]);
    return 2;
  }
  const std::string flight_dir = argv[1], ws = argv[2], poses = argv[3];
  std::string preset, colmap = "colmap";
  int poisson_depth = 11;
  bool peer = true;
  pipeline::DenseMeshOptions mo;
  for (int i = 4; i < argc; i += 2) {
    const std::string a = argv[i], v = i + 1 < argc ? argv[i + 1] : "";
    if (a == "--no-peer") {
      peer = false;
      --i;
      continue;
    }
    if (a == "--preset")
      preset = v;
    else if (a == "--cell")
      mo.mesh.cell_m = std::stod(v);
    else if (a == "--smoothing")
      mo.mesh.smoothing_m = std::stod(v);
    else if (a == "--min-support")
      mo.mesh.min_support = std::stod(v);
    else if (a == "--robust")
      mo.mesh.robust_threshold_m = std::stod(v);
    else if (a == "--poisson-depth")
      poisson_depth = std::stoi(v);
    else if (a == "--colmap")
      colmap = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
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
    const io::Trajectory known = io::ReadPoseFile(poses);
    const io::testing::TruthAlignment aligned = io::testing::AlignToTruth(
        known, truth, flight.cameras[0].calibration.cam_from_body.inverse());
    const Eigen::Isometry3d truth_from_poses = aligned.ate.truth_from_estimate;
    const std::vector<Eigen::Isometry3d>& true_world_from_cam0 = aligned.true_world_from_cam0;

    const std::string fused = ws + "/dense/fused.ply";
    const auto read = SteadyClock::now();
    const io::Mesh cloud = io::ReadPly(fused);
    std::printf("%s: %zu points (read in %.1f s)\n", fused.c_str(), cloud.vertices.size(),
                SecondsSince(read));

    const auto ours_clock = SteadyClock::now();
    pipeline::DenseMeshSummary ours_summary;
    const io::Mesh ours = pipeline::MeshDensePoints(cloud, mo, &ours_summary);
    const double ours_s = SecondsSince(ours_clock);

    std::printf("flue_mesher: %.1f s, grid %d x %d, %zu outliers\n", ours_s,
                ours_summary.mesh.grid_columns, ours_summary.mesh.grid_rows,
                ours_summary.mesh.outliers);
    std::fflush(stdout);
    const auto score = [&](const char* name, const io::Mesh& mesh, double seconds) {
      const io::testing::WallAccuracy a = io::testing::PresetWallAccuracy(
          preset, mesh, truth_from_poses, *rig, true_world_from_cam0);
      std::printf(
          "%-28s %7.1f s  %9zu vertices %9zu faces  mean %.2f mm from the true wall, %.2f %% of "
          "%zu seen within 3 cm\n",
          name, seconds, mesh.vertices.size(), mesh.faces.size(), a.mean_mm, 100 * a.completeness,
          a.seen);
      std::fflush(stdout);
    };
    char ours_name[64], peer_name[64];
    std::snprintf(ours_name, sizeof ours_name, "flue_mesher (%.0f mm cells)",
                  1000 * mo.mesh.cell_m);
    std::snprintf(peer_name, sizeof peer_name, "poisson_mesher (depth %d)", poisson_depth);
    score(ours_name, ours, ours_s);
    {
      io::Mesh points = cloud;
      points.faces.clear();
      std::printf(
          "the fused points themselves: mean %.2f mm from the true wall\n",
          io::testing::PresetWallAccuracy(preset, points, truth_from_poses, *rig, {}).mean_mm);
    }
    if (!peer) return 0;
    const std::string out =
        (std::filesystem::temp_directory_path() / "flue_bench_dense_mesh").string();
    std::filesystem::create_directories(out);
    io::ProcessOptions p;
    p.argv = {colmap,
              "poisson_mesher",
              "--input_path",
              fused,
              "--output_path",
              out + "/meshed-poisson.ply",
              "--PoissonMeshing.depth",
              std::to_string(poisson_depth),
              "--PoissonMeshing.trim",
              "10",
              "--PoissonMeshing.num_threads",
              "2"};
    p.log_path = out + "/poisson_mesher.log";
    std::filesystem::remove(p.log_path);
    const auto peer_clock = SteadyClock::now();
    const io::ProcessResult r = io::RunProcess(p);
    const double peer_s = SecondsSince(peer_clock);
    if (!r.ok()) throw Error("poisson_mesher failed; see " + p.log_path);
    io::Mesh peer = io::ReadPly(out + "/meshed-poisson.ply");
    const std::size_t dropped = io::DropNonFiniteVertices(peer);

    score(peer_name, peer, peer_s);
    if (dropped > 0) std::printf("  (poisson_mesher: %zu vertices not finite, dropped)\n", dropped);
    std::printf("time ratio poisson_mesher / flue_mesher: %.1f\n", peer_s / ours_s);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
