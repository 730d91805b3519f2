#pragma once

// A 2D elevation map of the ground: the type the elevation mapping (reconstruction/) fills
// and the landing-spot methods (planning/) read, and its files on disk.
//
// Grid convention (written down once, as grid_map does): cells are square, `cell_m` on a
// side, axis-aligned with the world's x and y (z up, ENU). Cell (i, j) has column i along +x
// and row j along +y; its centre is origin_m + ((i + 0.5) cell_m, (j + 0.5) cell_m), so
// origin_m is the outer corner of cell (0, 0), the map's minimum x and y. Values are stored
// row-major: index = j * width + i. Heights are world z in metres.
//   height_m      the cell's height estimate; NaN = unmeasured (never seen, or rejected).
//   variance_m2   its variance (m^2); NaN where unmeasured.
//   observations  how many measurements went into the cell; 0 where unmeasured.
// A moving (robot-centric, circular-buffer) map hands out an ElevationGrid copy with its
// cells in this order and origin_m at its current corner.
//
// On disk, a directory (what `flue elevation --out DIR` writes, what `flue landing DIR`
// reads):
//   height.tif        float32, one channel, NaN = unmeasured
//   variance.tif      float32, one channel, NaN = unmeasured
//   observations.tif  float32, one channel (counts), 0 = unmeasured
//   elevation.json    {"width": W, "height": H, "cell_m": c, "origin_m": [x0, y0],
//                      "frame": "...", "layers": [...]} and anything else the writer adds
//                      (e.g. "source", "method"); readers ignore keys they do not know.
// The TIFFs are map images seen from above, north (+y) up, as GeoTIFFs are: TIFF row 0 holds
// grid row j = H - 1, TIFF column c holds i = c. Only height.tif is required for reading;
// the reader fills variance 0 and observations 1 for measured cells where the others are
// missing.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace flue::io {

struct ElevationGrid {
  int width = 0;   // cells along x
  int height = 0;  // cells along y
  double cell_m = 0.05;
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  // outer corner of cell (0, 0)
  std::vector<float> height_m;                         // width * height, NaN = unmeasured
  std::vector<float> variance_m2;                      // width * height, NaN = unmeasured
  std::vector<float> observations;                     // width * height, 0 = unmeasured

  // A width x height grid with every cell unmeasured. Throws flue::InputError for a
  // non-positive size or cell.
  static ElevationGrid Unmeasured(int width, int height, double cell_m,
                                  const Eigen::Vector2d& origin_m);

  std::size_t Index(int i, int j) const { return static_cast<std::size_t>(j) * width + i; }
  bool Contains(int i, int j) const { return i >= 0 && j >= 0 && i < width && j < height; }
  bool Measured(int i, int j) const { return !std::isnan(height_m[Index(i, j)]); }
  Eigen::Vector2d CentreOf(int i, int j) const {
    return origin_m + cell_m * Eigen::Vector2d(i + 0.5, j + 0.5);
  }
  // The cell holding a point (it may lie outside the grid; test with Contains()).
  Eigen::Vector2i CellOf(const Eigen::Vector2d& p) const;
  std::size_t MeasuredCount() const;
  // Empty when the layers' sizes, the cell size and the origin agree with each other.
  std::string Check() const;
};

// Writes the directory described above (created if needed); flue::IoError when it fails.
// `extra` keys are merged into elevation.json (a JSON object as text; empty for none).
void WriteElevationGrid(const std::string& dir, const ElevationGrid& grid,
                        const std::string& extra_json = {});

// Reads a directory written as above, or a single float height TIFF. For a lone TIFF the
// cell size and origin come from an elevation.json beside it, else from `cell_m` (> 0) with
// the origin at (0, 0). flue::InputError naming the file when it is missing, not a float
// one-channel TIFF, or disagrees with elevation.json.
ElevationGrid ReadElevationGrid(const std::string& path, double cell_m = 0);

}  // namespace flue::io
