#pragma once

// wall.json ("flue unwrapped wall 1"): the pixel grid of an unwrapped wall and
// the frame it lies in, written by `flue unwrap` beside its layers and read by
// flue-review, `flue defects export`, `flue plan reinspect` and `--axis-from`.
//
// Coordinates: "image" pixels are the wall's full-resolution grid (x right,
// y down, 0 at the top-left corner, pixel centres at +0.5); (u, v) are metres
// on the wall (u = arc length at the fitted radius from theta = 0, v = height
// along the axis from its base); the chimney frame is the fitted axis's (z up
// the axis, theta counter-clockwise from +x seen from above); "world" is the
// mesh's frame, the frame of the poses it was made from.

#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "io/chimney_geometry.h"

namespace flue::io {

struct WallImageGrid {
  std::string folder;  // where wall.json and its layers are (set by the reader)
  ChimneyAxis axis;
  double mm_per_px = 1;
  int width_px = 0, height_px = 0;
  double u_min_m = 0, v_min_m = 0, v_max_m = 0;
  double deviation_range_mm = 10;         // the false-colour legend's +- range
  std::string colour_dzi, deviation_dzi;  // paths (below `folder`), empty when not written

  double MetresPerPx() const { return mm_per_px / 1000; }
  Eigen::Vector2d UvAt(const Eigen::Vector2d& image_px) const;
  Eigen::Vector2d ImageAt(const Eigen::Vector2d& uv) const;
  double ThetaDeg(const Eigen::Vector2d& uv) const;  // [0, 360)
  // The wall point at (u, v), `radial_m` out from the fitted surface.
  Eigen::Vector3d ChimneyPoint(const Eigen::Vector2d& uv, double radial_m = 0) const;
  Eigen::Vector3d WorldPoint(const Eigen::Vector2d& uv, double radial_m = 0) const;
  // Unit normal of the fitted surface at (u, v), pointing to the axis (into
  // the chimney, where the cameras are), world frame.
  Eigen::Vector3d WorldInwardNormal(const Eigen::Vector2d& uv) const;
};

// Reads FOLDER/wall.json (or the file itself). flue::InputError naming the
// file when it is missing or not a flue wall.json.
WallImageGrid ReadWallFile(const std::string& folder_or_json);
// Only the axis: for reusing one chimney's frame (`flue unwrap --axis-from`).
ChimneyAxis ReadWallAxis(const std::string& wall_json);

// Writes `path`: the grid (its folder is not written), `layers` (name -> file
// relative to the folder; "colour_dzi" and "deviation_dzi" are what the reader
// resolves) and `sections`, further top-level objects written as they are (the
// job's record: deviation parameters, mesh counts, fit, render, timings); the
// "deviation" section gets the grid's false_colour_range_mm. flue::IoError
// when writing fails.
void WriteWallFile(const std::string& path, const WallImageGrid& grid, const nlohmann::json& layers,
                   const nlohmann::json& sections);

}  // namespace flue::io
