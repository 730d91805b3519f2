// The dense job's options, stage names and the import stage's record
// (dense_job.h), beside the job itself (dense_job.cc).

#include <cmath>

#include "pipeline/dense_job.h"

namespace flue::pipeline {

std::string DenseJobOptions::Check() const {
  if (colmap.empty()) return "--colmap: give the COLMAP program";
  if (every_nth < 1) return "--every: N must be at least 1";
  if (cpu_every_nth < 1) return "--cpu-every: N must be at least 1";
  if (threads < 1) return "--threads: at least 1";
  if (bands < 1) return "--bands: at least 1";
  if (band < 0 || band > bands) return "--band: 1 to --bands (0: all)";
  if (!(band_overlap_m >= 0)) return "--band-overlap must not be negative";
  if (!(pair_depth_m > 0)) return "pair depth must be positive";
  if (max_pairs_per_image < 1) return "--pairs-per-image: at least 1";
  if (sift_features < 100) return "--sift-features: at least 100";
  if (poisson_depth < 5 || poisson_depth > 16) return "--poisson-depth: 5 to 16";
  if (!(poisson_trim >= 0)) return "--poisson-trim must not be negative";
  if (const std::string e = fusion.Check(); !e.empty()) return "CPU stereo: " + e;
  if (const std::string e = mesh.Check(); !e.empty()) return "flue_mesher: " + e;
  if (!(fast_max_depth_m > 0)) return "fast_model: the track depth limit must be positive";
  return {};
}

std::string DenseMeshFile(DenseMesher mesher) {
  return mesher == DenseMesher::kFlue ? "dense/meshed-flue.ply" : "dense/meshed-poisson.ply";
}

std::vector<std::string> DenseStageNames(bool cpu, bool from_fast, DenseMesher mesher) {
  std::vector<std::string> names = {"export"};
  if (from_fast) {
    names.push_back("fast_model");
  } else {
    for (const char* n : {"feature_extractor", "matcher", "point_triangulator", "bundle_adjuster"})
      names.push_back(n);
  }
  names.push_back("image_undistorter");
  if (cpu) {
    names.push_back("cpu_stereo");
  } else {
    names.push_back("patch_match_stereo");
    names.push_back("stereo_fusion");
  }
  names.push_back(mesher == DenseMesher::kFlue ? "flue_mesher" : "poisson_mesher");
  names.push_back("import");
  return names;
}

nlohmann::json ToJson(const DenseImportSummary& s) {
  nlohmann::json j;
  j["images"] = {{"exported", s.exported_images}, {"registered", s.registered_images}};
  j["points3D"] = s.points3d;
  j["cuda"] = s.cuda;
  j["backend"] = s.backend;
  if (s.trajectory) {
    const recon::TrajectoryError& e = *s.trajectory;
    j["trajectory_vs_known"] = {
        {"pairs", e.poses},       {"scale", s.baseline_scale},
        {"ate_mean_m", e.mean_m}, {"ate_rmse_m", e.rmse_m},
        {"ate_max_m", e.max_m},   {"method", "scale from the calibrated baseline, Horn alignment"}};
  }
  if (!s.refinement_check.is_null()) j["refinement_check"] = s.refinement_check;
  j["dense_input_model"] = s.dense_input_model;
  if (std::isfinite(s.band.min_m) || std::isfinite(s.band.max_m))
    j["band"] = {{"camera_min_z_m",
                  std::isfinite(s.band.min_m) ? nlohmann::json(s.band.min_m) : nlohmann::json()},
                 {"camera_max_z_m",
                  std::isfinite(s.band.max_m) ? nlohmann::json(s.band.max_m) : nlohmann::json()}};
  for (const DenseImportSummary::Camera& c : s.refined_cameras)
    j["refined_cameras"].push_back({{"id", c.id}, {"model", c.model}, {"params", c.params}});
  j["fused_points"] = s.fused_points;
  j["mesh"] = {{"path", s.mesh_file}, {"vertices", s.mesh_vertices}, {"faces", s.mesh_faces}};
  j["sparse"] = s.sparse;
  j["stages"] = s.stages;
  return j;
}

}  // namespace flue::pipeline
