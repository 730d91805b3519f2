#pragma once

// `flue devignette`: vignetting of each camera of a flight, estimated from how
// the same map points look in different images (reconstruction/vignetting.h),
// and optionally the flight written again with corrected images. Writes
//   vignetting_camN.json     the thin-plate splines, one per colour channel
//   attenuation_camN.png     the recovered attenuation A (16-bit, A * 65535, BGR)
//   colour_distances.png     the paper's Fig. 21: pairwise colour distances before/after
//   summary.json             observations, fits, extrapolated regions, distances, times
//   flight/                  with `apply`: the flight with corrected (cropped) images
//
// The observations come from a COLMAP text model of the flight: `flue fast`'s
// sparse/ or COLMAP's own, whose image names are paths below the flight root
// (mav0/cam0/data/<t>.png). Each map point is projected into every image of
// the model; an observation's colour is the mean of a patch there. The reference of a point is the
// median of its observations as the paper has it, re-estimated from the corrected observations a
// few times: a point seen only nearby in the image says little about the vignetting against its own
// median, but chained through the re-estimated references the fit integrates it.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/colmap_model.h"
#include "io/dataset.h"
#include "io/progress.h"
#include "reconstruction/colour_vignetting.h"

namespace flue::pipeline {

struct DevignetteOptions {
  std::string model_dir;  // COLMAP text model (cameras.txt, images.txt, points3D.txt)
  recon::VignettingFitOptions fit;
  double patch_fraction = 0.025;  // colour = mean of a square this wide (x image width)
  std::size_t max_points = 6000;  // map points used, evenly thinned
  // Fits, each with references from the last fit's correction: the error
  // keeps falling over the first rounds (docs/tuning.md).
  int reference_rounds = 8;
  int saturated_level = 250;  // an observation with a channel at or above this is dropped
  bool apply = false;         // write the corrected flight
  bool crop = false;          // ... cropped to recon::CentreCrop
  ProgressCallback progress;  // stages "observations", "fitting", "correcting"
  std::string Check() const;
};

struct CameraDevignetting {
  std::string name;  // "cam0"
  std::size_t observations = 0;
  std::array<recon::VignettingFitSummary, 3> fits;  // per channel, the last round
  double min_attenuation = 1;                       // over the image
};

struct DevignetteSummary {
  std::size_t points = 0, observations = 0;
  std::size_t unmatched_images = 0;      // images of the model not in the flight
  std::size_t dropped_observations = 0;  // outside the image or saturated
  std::vector<CameraDevignetting> cameras;
  double median_distance_before = 0, median_distance_after = 0;  // Manhattan, 8-bit
  std::size_t corrected_images = 0;
  double seconds_observations = 0, seconds_fit = 0, seconds_apply = 0;
  // What it was run with, for the record.
  std::string model_dir;
  int reference_rounds = 0;
  std::size_t distance_pairs = 0;  // observation pairs behind the median distances
  bool applied = false, cropped = false;
};

// summary.json.
nlohmann::json ToJson(const DevignetteSummary& summary);

struct FlightVignetting {
  std::vector<recon::ColourVignetting> cameras;  // as flight.cameras
  DevignetteSummary summary;
  std::vector<double> distances_before, distances_after;  // the pairs' Manhattan distances
};

// The estimate alone, from a model in memory (`flue fast` devignettes its own
// texture this way): no files. `options.model_dir` may be empty.
FlightVignetting EstimateVignetting(const io::Dataset& flight, const io::ColmapModel& model,
                                    const DevignetteOptions& options);
// vignetting_camN.json, attenuation_camN.png and colour_distances.png into `out_dir`.
void WriteVignettingFiles(const std::string& out_dir, const FlightVignetting& vignetting);

// Estimates, writes the files above into `out_dir`, and with `apply` the
// corrected flight into out_dir/flight. Throws flue::InputError when the model
// does not belong to the flight or a camera has no observations (naming it),
// flue::IoError when reading or writing fails, flue::Cancelled.
FlightVignetting Devignette(const io::Dataset& flight, const std::string& out_dir,
                            const DevignetteOptions& options);

}  // namespace flue::pipeline
