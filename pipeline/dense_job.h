#pragma once

// flue dense: the off-site dense reconstruction as a resumable chain of stages
// in one COLMAP workspace, with the flight's known poses.
//
//   export              images (every Nth stereo pair, both cameras, one folder
//                       per camera) and export.json (names, poses, calibration)
//   feature_extractor   COLMAP SIFT on the CPU (--SiftExtraction.use_gpu 0), one
//                       camera per folder; then flue reads the image ids COLMAP
//                       chose back from database.db, sets the database cameras
//                       to the calibration and writes sparse/known (the known
//                       poses: cameras.txt, images.txt with blank POINTS2D lines,
//                       empty points3D.txt)
//   matcher             matches_importer on pairs.txt: the stereo partner and the
//                       images whose views of the wall overlap (from the poses)
//   point_triangulator  sparse/triangulated, poses and intrinsics fixed
//   bundle_adjuster     sparse/refined, refining the intrinsics (shared per camera);
//                       checked against the calibration (focal lengths, the
//                       stereo baseline): a drifted refinement is reported in
//                       sparse/refined/flue_check.json and not used
//   image_undistorter   dense/ (COLMAP's dense workspace)
//   patch_match_stereo, stereo_fusion  (COLMAP, CUDA only) dense/fused.ply
//   cpu_stereo          where COLMAP has no CUDA, instead of the two above:
//                       recon::FuseStereoDepth on the flight's rectified stereo
//                       pairs (all of them by default) with the known poses
//                       -> dense/fused.ply
//   flue_mesher         flue's height-field mesher at 5 mm (pipeline/dense_mesh.h)
//                       -> dense/meshed-flue.ply; the default
//   poisson_mesher      COLMAP's (CPU) -> dense/meshed-poisson.ply (--mesher poisson)
//   import              reads the refined model and the mesh back, compares
//                       COLMAP's trajectory with the known one, summary.json
//
// With flue fast's output (`from_fast`: its sparse/ model and trajectory.tum,
// which must be the poses the flight was loaded with) the COLMAP sparse
// stages are not run: after export,
//   fast_model          sparse/fast: the export's cameras and images at the
//                       known poses, and the fast map's points, each with a
//                       track of the exported images it projects into from
//                       the side its own observations saw it from
// and the dense stages start from it (image_undistorter, whose depth ranges
// for patch_match_stereo come from those points).
//
// Each external stage runs from an argv vector with its own log in logs/, its
// output is checked, and its completion is recorded in flue_dense.json, so a
// rerun resumes at the first stage not completed and `from` reruns from a stage.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "io/progress.h"
#include "pipeline/dense_export.h"
#include "pipeline/dense_mesh.h"
#include "reconstruction/dense_fusion.h"
#include "reconstruction/trajectory_error.h"

namespace flue::pipeline {

enum class DenseBackend { kAuto, kColmap, kCpu };
enum class DenseMesher { kFlue, kPoisson };

// The mesh file a mesher writes, relative to the workspace:
// "dense/meshed-flue.ply" or "dense/meshed-poisson.ply".
std::string DenseMeshFile(DenseMesher mesher);

struct DenseJobOptions {
  std::string colmap = "colmap";               // the program: a path, or a name looked up in PATH
  int every_nth = 4;                           // export every Nth stereo pair (the paper's choice)
  std::string from;                            // rerun from this stage (and everything after it)
  std::string until;                           // stop after this stage; empty: the last
  DenseBackend backend = DenseBackend::kAuto;  // kAuto: COLMAP's when it has CUDA
  int threads = 2;                             // for COLMAP and the CPU path
  int sift_features = 8192;   // COLMAP's SiftExtraction.max_num_features (its default)
  double pair_depth_m = 1.5;  // views overlap where their axes meet the wall this far out
  int max_pairs_per_image = 20;
  // bundle_adjuster's refinement is not used by the dense stages when it moves
  // a focal length or the stereo baseline's scale by more than these.
  double max_focal_change = 0.05;
  double max_scale_change = 0.05;
  std::string from_fast;  // flue fast's output folder: its map replaces the COLMAP sparse stages
  double fast_max_depth_m = 3.0;  // fast_model: a point's track holds images nearer than this
  DenseMesher mesher = DenseMesher::kFlue;
  DenseMeshOptions mesh;   // flue_mesher
  int poisson_depth = 11;  // COLMAP's PoissonMeshing.depth
  double poisson_trim =
      10;  // COLMAP's PoissonMeshing.trim (its default): drops the closed surface's caps
  int cpu_every_nth = 1;             // the CPU path uses every Nth stereo pair of the flight
  recon::DenseFusionOptions fusion;  // the CPU path
  // Beyond one machine: the flight split into `bands` bands of camera height
  // (equal shares of the heights flown), each widened by band_overlap_m on
  // both sides and run as a complete job in WORKSPACE/band_K (K = 1..bands),
  // then merged. `band` > 0 runs only band K (one task of a job array); the
  // merge runs once all bands are done. See docs/dense_cluster.md.
  int bands = 1;
  int band = 0;
  double band_overlap_m = 0.5;
  std::string project_db;  // the project's SQLite file to record the job in; empty: none
  ProgressCallback progress;
  std::function<void(const std::string&)> on_stage;  // "starting X", "X skipped (done)", ...
  std::string Check() const;
};

struct DenseStageRecord {
  std::string name;
  bool ran = false;  // ran in this call (false: done before, or not reached)
  double seconds = 0;
  std::string log;  // relative to the workspace, empty for flue's own stages
};

// What the import stage found in the workspace: WORKSPACE/summary.json.
struct DenseImportSummary {
  std::size_t exported_images = 0, registered_images = 0, points3d = 0;
  bool cuda = false;
  std::string backend;  // "colmap" or "cpu"
  // COLMAP's cam0 centres against the known ones, with COLMAP's scale from the
  // calibrated baseline (as in the paper), when three pairs or more registered.
  std::optional<recon::TrajectoryError> trajectory;
  double baseline_scale = 0;
  nlohmann::json refinement_check;  // sparse/refined/flue_check.json, null when none
  std::string dense_input_model;    // relative to the workspace
  HeightBand band;
  struct Camera {
    std::int64_t id = 0;
    std::string model;
    std::vector<double> params;
  };
  std::vector<Camera> refined_cameras;
  std::size_t fused_points = 0, mesh_vertices = 0, mesh_faces = 0;
  std::string mesh_file;  // DenseMeshFile of the mesher used
  std::string sparse;     // "colmap", or the flue fast output the model came from
  nlohmann::json stages;  // flue_dense.json's record of the stages completed
};

nlohmann::json ToJson(const DenseImportSummary& summary);

struct DenseJobSummary {
  std::vector<DenseStageRecord> stages;  // in order, the ones this call covered
  bool cuda = false;
  std::string backend;       // "colmap" or "cpu"
  std::string summary_path;  // WORKSPACE/summary.json once import ran
};

// "heights 1200 mm to 4500 mm", "all heights": how a band is named in the
// workspace's state and the job's messages.
std::string BandText(const HeightBand& band);

// WORKSPACE/band_K.
std::string BandWorkspace(const std::string& workspace, int band);

// Joins the bands' meshes (`mesh_file`, DenseMeshFile) and fused points into
// WORKSPACE/`mesh_file` and WORKSPACE/dense/fused.ply: each band keeps the faces (points) between
// the middles of its overlaps with its neighbours. Writes WORKSPACE/summary.json and returns its
// path. Throws flue::Error naming a band whose results are missing.
std::string MergeDenseBands(const std::string& workspace, int bands, double overlap_m,
                            const std::string& mesh_file);

// The stage names in order for a backend (cpu: flue's CPU stereo, else
// COLMAP's), a sparse model from flue fast or COLMAP's stages, and a mesher.
std::vector<std::string> DenseStageNames(bool cpu, bool from_fast = false,
                                         DenseMesher mesher = DenseMesher::kFlue);

// Whether bundle_adjuster's refinement may feed the dense stages: refused when
// a focal length moved by more than max_focal_change (relative) or the stereo
// baseline's scale by more than max_scale_change. `exported` holds the images
// as stereo pairs (cam0, cam1, cam0, ...) at their known poses, `known` the
// calibrated cameras, `refined` COLMAP's model; images and cameras are matched
// by name and COLMAP camera id (index + 1 where a model has no ids).
struct RefinementCheck {
  bool accepted = false;
  std::vector<std::string> reasons;  // why not, for the log and flue_check.json
  double max_focal_change = 0;       // largest |f_refined / f_known - 1|
  double baseline_scale = 0;         // calibrated baseline / COLMAP's; 0: no pair registered
};
RefinementCheck CheckRefinement(const io::ColmapModel& exported, const io::ColmapModel& known,
                                const io::ColmapModel& refined, double baseline_m,
                                const DenseJobOptions& o);

// Runs (or resumes) the job. `flight` must have poses (the known ones).
// Throws flue::InputError for bad options, a flight without poses or a
// workspace made from another flight; flue::Error naming the stage and its
// log when a stage fails or leaves no usable output; flue::Cancelled (the
// stage's processes stopped, earlier stages kept) when progress asks to stop.
DenseJobSummary RunDenseJob(const io::Dataset& flight, const std::string& workspace,
                            const DenseJobOptions& options);

}  // namespace flue::pipeline
