#pragma once

// `flue defects suggest`: defect candidates over a whole unwrapped wall
// (recon::SuggestDefectsInBlock on its deviation layer), read block by block
// from deviation_mm.tif so that memory stays bounded for any wall size, the
// pieces of one defect that blocks cut merged again, stored in the project as
// suggestions apart from its confirmed defects.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "io/progress.h"
#include "io/project_db.h"
#include "reconstruction/defect_suggestions.h"

namespace flue::pipeline {

struct SuggestOptions {
  recon::DefectSuggestOptions detect;  // its mm_per_px is set from wall.json
  int block_px = 2048;                 // blocks of the layer processed at once (plus margins)
  double margin_m = 0.3;               // context read around each block, metres
  int threads = 0;                     // 0: the machine's cores
  ProgressCallback progress;           // stage "blocks"
  std::string Check() const;
};

struct SuggestSummary {
  int width_px = 0, height_px = 0;
  double mm_per_px = 0;
  bool wraps = false;  // the wall goes once round: blocks at the seam read across it
  std::size_t blocks = 0, candidates = 0;
  std::size_t masked_installation_px = 0, masked_opening_px = 0;
  double residual_sigma_mm = 0;  // median over blocks
  double seconds = 0;
};

// Candidates in wall coordinates (u, v metres; io::WallImageGrid), by score,
// highest first. `shape_uv`: a crack's centre line or a region's outline.
struct WallCandidate {
  recon::DefectCandidate found;  // its shape and box in pixels of the whole wall
  std::vector<Eigen::Vector2d> shape_uv;
  double u_min = 0, u_max = 0, v_min = 0, v_max = 0;
};

// Throws flue::InputError for a folder without wall.json or deviation_mm.tif
// (naming it) or invalid options; flue::Cancelled from progress.
std::vector<WallCandidate> SuggestDefects(const std::string& wall_dir, const SuggestOptions& options,
                                          SuggestSummary* summary = nullptr);

struct SuggestIntoProjectSummary {
  SuggestSummary scan;
  std::size_t stored = 0;
  std::size_t skipped_known = 0;  // overlapping an accepted, rejected or confirmed defect
  std::size_t replaced = 0;       // earlier open suggestions removed
};

// Runs SuggestDefects on the project's wall (or `wall_dir` when not empty)
// and replaces the project's open suggestions with the new ones, leaving out
// those that overlap a rejected or accepted suggestion or a defect.
SuggestIntoProjectSummary SuggestIntoProject(io::ProjectDatabase* db, const std::string& wall_dir,
                                             const SuggestOptions& options);

}  // namespace flue::pipeline
