#pragma once

// `flue report`: a review project as a self-contained static site for the
// chimney's owner and the structural engineer, and optionally a PDF of it.
//
//   OUT/index.html     the report: the wall in OpenSeadragon (colour and deviation
//                      layers, opacity, height/angle grid, scale bar), every defect
//                      drawn and clickable, the defect table (sortable, filtered,
//                      linked both ways with the viewer), the flight and the
//                      reconstruction at a glance, the reinspection mission
//   OUT/print.html     the same content for paper: the wall's overview, one page a defect
//   OUT/data.js        everything the pages show, as `window.FLUE_REPORT = {...}` (a
//                      script, so that the pages open from disk: file:// forbids fetch)
//   OUT/wall/          the Deep Zoom levels the report needs, down to max_zoom_mm_per_px
//   OUT/img/           the overview, the coverage map, each defect's wall crop and
//                      its best source images, cropped round the defect
//   OUT/mission/       reinspect.plan and reinspection.json (QGroundControl)
//   OUT/report.pdf     with `pdf`: print.html printed by headless Chromium
//
// The HTML, CSS and JavaScript are embedded at build time, OpenSeadragon with
// them (pipeline/report_site/, from its npm package), so the binary writes a
// report from anywhere and the report opens offline. Content the project lacks
// (no wall, a defect off the wall, a missing source image, no flight) is said
// where it would be shown, and listed in the summary's problems.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "io/progress.h"

namespace flue::pipeline {

// One flight image that saw a wall point (the review GUI's ImagesSeeing, best first).
struct ReportSourceView {
  std::string path;             // the image file
  Eigen::Vector2d pixel{0, 0};  // where the point is in it
  double angle_deg = 0;         // view ray against the wall normal
  double distance_m = 0;
};
// Finds the images of `flight` that saw `point` (world frame) on a wall facing
// `inward_normal`, best first.
using SourceViewFinder = std::function<std::vector<ReportSourceView>(
    const io::Dataset& flight, const Eigen::Vector3d& point, const Eigen::Vector3d& inward_normal)>;

struct ReportOptions {
  std::string project;  // the review project (SQLite), as `flue project` made it
  std::string
      out_dir;  // created; an earlier report in it is replaced, another non-empty folder refused
  // The finest level carried, mm per pixel: levels finer than this are left
  // out (the report's size is bounded by it); never finer than the wall's own.
  double max_zoom_mm_per_px = 2;
  int crop_px = 480;                  // defect crops of the wall, longest side in pixels
  double crop_margin_m = 0.25;        // wall shown round a point defect (and round a box)
  int views_per_defect = 2;           // source image crops per defect
  int overview_px = 2000;             // the overview image's longest side
  SourceViewFinder find_views;        // empty: no source image crops (said in the report)
  std::string flue_version;           // shown in the report
  bool pdf = false;                   // also print report.pdf with Chromium
  std::string chromium = "chromium";  // the browser for `pdf` (PATH lookup without a '/')
  ProgressCallback progress;          // stages "pyramid", "defects", "pdf"

  // Empty when valid, else what is wrong.
  std::string Check() const;
};

struct ReportSummary {
  std::string index_html;  // OUT/index.html
  std::string pdf;         // OUT/report.pdf, empty without `pdf`
  bool has_wall = false;
  int levels = 0;                   // Deep Zoom levels carried per layer
  double carried_mm_per_px = 0;     // the finest level's scale
  std::size_t tiles = 0;            // tiles copied, all layers
  std::size_t defects = 0;          // shown (not removed)
  std::size_t defects_outside = 0;  // not on the wall's image
  std::size_t source_crops = 0;
  std::uintmax_t bytes = 0;           // the whole report folder
  std::vector<std::string> problems;  // what the report says is missing
  double seconds = 0;
  double seconds_pyramid = 0, seconds_pdf = 0;
};

// Writes the report. Throws flue::InputError for bad options, a missing
// project or a wall whose pyramid cannot be read, a missing OpenSeadragon
// (the build had no npm package) or Chromium (`pdf`); flue::IoError when
// writing fails or Chromium writes no PDF; flue::Cancelled from progress.
ReportSummary WriteReport(const ReportOptions& options);

nlohmann::json ToJson(const ReportSummary& summary);

}  // namespace flue::pipeline
