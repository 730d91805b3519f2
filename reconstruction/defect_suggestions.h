#pragma once

// Defect candidates on an unwrapped wall: what breaks the masonry's pattern in
// the deviation layer, found block by block so that a wall of any size is
// scanned in bounded memory (pipeline/suggest_job.h streams the blocks and
// merges what crosses their edges).
//
// The deviation layer (recon::WallDeviation) keeps bricks, joints and defects;
// the steps, in a block of it (millimetres, + into the wall, NaN off the wall):
//  1. Installations and openings: at a coarse scale, what stands out further
//     than `max_protrusion_mm` (a ladder, a pipe) and recesses deeper than
//     `opening_depth_mm` larger than `max_area_m2` (a door, a flue inlet) are masked, with a margin, and
//     counted, never proposed.
//  2. The pattern: the horizontal joints are the same along a course, so each
//     row's median over `row_window_m` (interpolated between windows) is
//     subtracted; what is left of the lattice are the vertical joints, short
//     straight vertical lines the height of one course, told apart from cracks
//     in step 4.
//  3. Recesses and protrusions: the residual, median-filtered at a coarse
//     scale (so joints and cracks go), thresholded at `min_depth_mm` and
//     `min_sigmas` robust sigmas; regions of at least `min_area_m2`.
//  4. Cracks: a Hessian ridge filter (two scales) on the residual at full
//     resolution; ridge pixels into pieces, pieces linked across the joints that
//     cut them; a chain is a crack when it is long enough and not one straight
//     axis-aligned line (a joint).
// Categories are guesses for the operator to confirm: "missing_brick" for
// recesses deeper than `missing_brick_mm`, else "spalling"; "displaced" for
// protrusions; "crack".

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <opencv2/core/mat.hpp>

namespace flue::recon {

struct DefectSuggestOptions {
  double mm_per_px = 2;           // the layer's scale (wall.json)
  double row_window_m = 1.0;      // horizontal joints: the row median's window
  double coarse_m = 0.008;        // recesses: the coarse grid, metres a cell (one pixel of
                                  // a coarser layer)
  double min_depth_mm = 4;        // recesses and protrusions at least this deep
  double min_sigmas = 4;          // and this many robust sigmas of the residual
  double min_area_m2 = 0.0025;    // smaller regions are not proposed (5 x 5 cm)
  double max_area_m2 = 0.6;       // larger recesses are openings (doors, inlets)
  double opening_depth_mm = 15;   // an opening's recess is at least this deep
  double max_protrusion_mm = 40;  // what stands out further is an installation
  // An installation's pieces this far apart up the wall are one (a ladder's
  // rungs, a pipe's brackets), and the wall this close to it is left out: the
  // smooth surface the deviation is measured from bends around it, and its
  // sides, seen askew, unwrap as deep recesses.
  double installation_gap_m = 0.6;
  double installation_margin_m = 0.1;
  // The wall this close to where the layer has no data is not scanned: the
  // surface the deviation is measured from is fitted to one side there.
  double edge_margin_m = 0.2;
  double missing_brick_mm = 18;   // recesses deeper than this: "missing_brick"
  double crack_min_depth_mm = 1;  // ridge pixels this far below their ring
  double crack_min_length_m = 0.08;
  double crack_link_m = 0.02;       // pieces whose ends are this close are one crack
  double joint_straight_m = 0.004;  // without courses: a chain within this of one or two
                                    // axis-aligned lines is a joint (or an opening's edge)
  std::string Check() const;        // empty when valid, else what is wrong
};

struct DefectCandidate {
  std::string category;  // crack, missing_brick, spalling, displaced
  double score = 0;      // higher: more certain (sigmas times the size's log)
  double depth_mm = 0;   // median over the candidate against its ring, + recess
  double sigmas = 0;     // depth over the ring's robust sigma
  double area_m2 = 0;    // regions
  double length_m = 0;   // cracks
  bool polyline = false;  // true: `shape` is a crack's centre line, else a polygon
  std::vector<Eigen::Vector2d> shape;  // pixels of the block (x right, y down)
  cv::Rect box;                        // pixels of the block
};

struct DefectBlockSummary {
  std::size_t masked_installation_px = 0, masked_opening_px = 0;
  std::size_t edge_px = 0;  // left out within edge_margin_m of no data
  double residual_sigma_mm = 0;  // robust sigma of the residual (step 2)
  std::size_t ridge_pieces = 0, joint_pieces = 0;  // joint_pieces: chains taken for joints
  int course_pitch_px = 0;  // the masonry's courses, 0: none found
};

// The candidates in `deviation_mm` (CV_32FC1, NaN off the wall). Throws
// flue::InputError for another type or invalid options.
std::vector<DefectCandidate> SuggestDefectsInBlock(const cv::Mat& deviation_mm,
                                                   const DefectSuggestOptions& options,
                                                   DefectBlockSummary* summary = nullptr);

}  // namespace flue::recon
