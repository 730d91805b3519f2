#pragma once

// The workspace side of `flue dense` (see dense_job.h): exporting a flight's
// frames with their known poses, and the files COLMAP is given.

#include <limits>
#include <string>
#include <vector>

#include "io/colmap_model.h"
#include "io/dataset.h"
#include "io/progress.h"

namespace flue::pipeline {

// The export: a COLMAP model of the known poses whose image 2k is stereo pair
// k's cam0 and 2k + 1 its cam1, names "cam0/<file>", "cam1/<file>" below
// WORKSPACE/images. Written to WORKSPACE/sparse/export (ids = index + 1).
struct DenseExport {
  io::ColmapModel model;
  std::vector<std::string> skipped;  // frames without a pose, relative to the flight
};

// A band of camera heights (world z of cam0's centre), metres.
struct HeightBand {
  double min_m = -std::numeric_limits<double>::infinity();
  double max_m = std::numeric_limits<double>::infinity();
  bool Contains(double z) const { return z >= min_m && z <= max_m; }
};

// Every Nth stereo pair (index into flight.stereo_pairs) whose cam0 has a pose
// inside `band`; the frames without a pose are added to `skipped`.
struct PosedPair {
  std::size_t pair = 0;
  Eigen::Isometry3d world_from_cam0 = Eigen::Isometry3d::Identity();
};
std::vector<PosedPair> SelectPairs(const io::Dataset& flight, int every_nth, const HeightBand& band,
                                   std::vector<std::string>* skipped);

// `bands` bands of equal height over the cameras' heights, each widened by
// `overlap_m` on both sides (so neighbouring bands share views).
std::vector<HeightBand> SplitIntoBands(const io::Dataset& flight, int bands, double overlap_m);

// Copies (or hard-links) the frames of every Nth stereo pair in `band`. Throws
// flue::InputError for a flight without poses, two cameras or any pair with a
// pose; flue::IoError when writing fails.
DenseExport ExportFlight(const io::Dataset& flight, const std::string& workspace, int every_nth,
                         const HeightBand& band, const ProgressCallback& progress);

// The export's model with COLMAP's ids from the database that
// feature_extractor filled, whose cameras are set to the calibration. Throws
// flue::Error naming the images that are missing or have no keypoints.
io::ColmapModel KnownModel(const io::ColmapModel& exported, const std::string& database_path);

// sparse/fast (dense_job.h's fast_model stage): `exported`'s cameras and
// images at the known poses, with the points of flue fast's map (`fast`, its
// OUT/sparse model, in the frame of the same poses). A point's track is every
// exported image it projects into (in front, nearer than max_depth_m, inside
// the image) from within 70 degrees of the mean direction its own
// observations saw it from (the wall's side); a point in fewer than two
// images is dropped. Throws flue::InputError when the map's cameras are not
// where the export's are (another flight's map, or poses in another frame).
io::ColmapModel ModelFromFastMap(const io::ColmapModel& exported, const io::ColmapModel& fast,
                                 double max_depth_m);

// The fast_model stage: ModelFromFastMap of the model in `fast_sparse_dir`,
// written as a text model to `out_dir`. Errors name `fast_sparse_dir`.
struct FastModelSummary {
  std::size_t points = 0, observations = 0, images = 0;
};
FastModelSummary WriteFastModel(const io::ColmapModel& exported, const std::string& fast_sparse_dir,
                                const std::string& out_dir, double max_depth_m);

// Image pairs worth matching: each image's stereo partner and the images whose
// optical axes meet a wall `depth_m` away within `depth_m` of its own (the
// views overlap by half or more) and point within 60 degrees of it, at
// most `max_per_image` nearest ones. Written as COLMAP's matches_importer pair
// list ("name1 name2" per line); returns the number of pairs.
std::size_t WriteMatchPairs(const io::ColmapModel& model, const std::string& path, double depth_m,
                            int max_per_image);

}  // namespace flue::pipeline
