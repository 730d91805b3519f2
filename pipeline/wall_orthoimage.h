#pragma once

// The unwrapped wall of a chimney mesh as orthoimages: the job behind
// `flue unwrap` (and the review GUI's "unwrap" action). Fits the axis, unwraps,
// computes the deviation layer, renders 800 x 600 GL tiles and streams them into
// the outputs, so no layer ever sits in memory at full resolution:
//   colour.tif         pyramidal tiled BigTIFF, 8-bit RGB (JPEG)
//   deviation_mm.tif   pyramidal tiled BigTIFF, float32 millimetres, NaN off the wall
//   colour.dzi, deviation.dzi (+ _files/)   Deep Zoom, deviation in false colour
//   deviation_legend.png                    the false-colour scale
//   wall.json          scale, pixel grid, theta origin, axis, counts and timings
//   wall.vtp           with `vtp`: the mesh with each vertex's deviation_mm (ParaView)

#include <optional>
#include <string>

#include <opencv2/core/types.hpp>

#include "io/mesh.h"
#include "io/progress.h"
#include "io/tiled_tiff.h"
#include "io/wall_file.h"
#include "reconstruction/axis_fit.h"
#include "reconstruction/deviation.h"
#include "render/gl_context.h"

namespace flue::pipeline {

struct WallOrthoimageOptions {
  double mm_per_px = 2;  // image scale; used when width_px == 0
  int width_px = 0;      // > 0: the scale that makes the wall this wide instead
  bool cone = false;     // fit a tapering axis
  // Set: use this axis instead of fitting one, so walls of several meshes of one
  // chimney (fast and dense) share their pixel grid.
  std::optional<io::ChimneyAxis> axis;
  cv::Size tile{800, 600};  // render tiles (px), at most the GL viewport limit
  render::GlBackend backend = render::GlBackend::kOsMesa;
  recon::DeviationOptions deviation;  // smoothing length, robust threshold
  double range_mm = 10;               // false colour spans [-range, +range]
  bool deep_zoom = true;              // also write the DZI pyramids
  bool vtp = false;           // also write wall.vtp (reads the whole mesh into memory for it)
  ProgressCallback progress;  // stages "axis", "deviation", "bins", then per output
  std::string Check() const;
};

struct WallOrthoimageSummary {
  io::WallImageGrid grid;  // what wall.json's grid says (its folder the output's)
  io::ChimneyAxis axis;
  recon::AxisFitSummary fit;
  bool axis_given = false;  // options.axis, not fitted
  double mm_per_px = 0;
  int width_px = 0, height_px = 0;
  std::size_t vertices = 0, faces = 0, seam_faces = 0;
  bool has_colour = false;
  std::string texture;  // the mesh's texture image, empty for none
  recon::DeviationOptions deviation_options;
  recon::DeviationSummary deviation;
  bool deep_zoom = false;
  std::size_t tiles_rendered = 0;  // GL tiles, over all outputs
  std::size_t face_row_entries = 0;
  std::string gl;       // the context's description
  std::string backend;  // osmesa or glfw
  cv::Size tile;
  double seconds_fit = 0, seconds_deviation = 0, seconds_render = 0, seconds_total = 0;
};

// wall.json: the grid (io::WriteWallFile) and this record of how it was made.
void WriteWallJson(const std::string& path, const WallOrthoimageSummary& summary);

// Writes the outputs into `out_dir` (created if needed). Throws flue::InputError
// for an empty mesh, bad options or a wall too large for the scale (> 2^31 px a
// side), flue::Error when GL fails, flue::IoError when writing fails,
// flue::Cancelled from progress.
// The mesh is read in passes (axis, vertices, faces): the job holds each
// vertex's unwrapped coordinates (about 40 bytes) and one or two rows of tiles'
// triangles, sorted by row into temporary files under `out_dir`/.rows, so a
// PLY larger than memory unwraps through io::PlyMeshBlocks. Also throws
// flue::InputError naming a vertex that is not finite or a face that refers to
// no vertex.
WallOrthoimageSummary RenderWallOrthoimage(const io::MeshBlocks& mesh, const std::string& out_dir,
                                           const WallOrthoimageOptions& options);
WallOrthoimageSummary RenderWallOrthoimage(const io::Mesh& mesh, const std::string& out_dir,
                                           const WallOrthoimageOptions& options);

}  // namespace flue::pipeline
