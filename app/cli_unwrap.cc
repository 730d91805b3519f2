// flue unwrap: a chimney mesh as unwrapped wall orthoimages.

#include <cctype>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "io/error.h"
#include "io/mesh_file.h"
#include "io/wall_file.h"
#include "pipeline/wall_orthoimage.h"

namespace flue::app {

void AddUnwrapCommand(CLI::App& app, CommandContext& context) {
  auto options = std::make_shared<pipeline::WallOrthoimageOptions>();
  auto mesh_path = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  auto tile = std::make_shared<std::string>("800x600");
  auto backend = std::make_shared<std::string>("osmesa");
  CLI::App* cmd = app.add_subcommand(
      "unwrap",
      "Unwrap a chimney mesh (PLY) into orthoimages of its wall: colour and depth deviation as "
      "pyramidal tiled BigTIFFs (GDAL, QGIS, libvips) and Deep Zoom pyramids (OpenSeadragon), "
      "with wall.json giving the scale and frame.");
  cmd->add_option("MESH", *mesh_path,
                  "Mesh: PLY (ascii or binary; per-vertex colour optional) or OBJ with a texture "
                  "(flue fast's mesh_textured.obj: colour from its atlas). A PLY header's "
                  "counts must fit in the file's bytes; OBJ face indices must name vertices and "
                  "texture coordinates the file has")
      ->required();
  cmd->add_option("--out", *out_dir, "Output folder")->required();
  CLI::Option* scale =
      cmd->add_option("--mm-per-px", options->mm_per_px, "Image scale, mm per pixel")
          ->capture_default_str();
  cmd->add_option("--width", options->width_px, "Image width in pixels (sets the scale instead)")
      ->excludes(scale);
  auto axis_from = std::make_shared<std::string>();
  CLI::Option* cone = cmd->add_flag("--cone", options->cone, "Fit a tapering (conic) chimney");
  cmd->add_option("--axis-from", *axis_from,
                  "Use the axis of an earlier wall.json instead of fitting (same pixel grid for "
                  "the fast and the dense mesh)")
      ->check(CLI::ExistingFile)
      ->excludes(cone);
  cmd->add_option("--tile", *tile, "Render tile WIDTHxHEIGHT, at most 16384 a side")
      ->capture_default_str();
  cmd->add_option("--gl", *backend, "OpenGL: osmesa (headless) or glfw (desktop GPU)")
      ->check(CLI::IsMember({"osmesa", "glfw"}))
      ->capture_default_str();
  cmd->add_option("--smoothing", options->deviation.smoothing_m,
                  "Deviation layer: shapes smoother than this many metres are removed")
      ->capture_default_str();
  cmd->add_option("--robust", options->deviation.robust_threshold_m,
                  "Deviation layer: offsets further than this (m) from the smooth wall do not "
                  "shape it (a ladder, missing bricks)")
      ->capture_default_str();
  cmd->add_option("--range-mm", options->range_mm, "False-colour range of the deviation, +- mm")
      ->capture_default_str();
  cmd->add_flag("!--no-dzi", options->deep_zoom, "Skip the Deep Zoom pyramids");
  cmd->add_flag(
      "--vtp", options->vtp,
      "Also write wall.vtp: the mesh with each vertex's deviation_mm, for ParaView (reads "
      "the whole mesh into memory)");
  cmd->callback([=, &context] {
    context.run = [=, &context] {
      ParseSize("--tile", *tile, options->tile.width, options->tile.height);
      options->backend = *backend == "glfw" ? render::GlBackend::kGlfw : render::GlBackend::kOsMesa;
      if (!axis_from->empty()) options->axis = io::ReadWallAxis(*axis_from);
      options->progress = context.progress->Callback();
      // A PLY is read in passes from disk, so meshes larger than memory unwrap
      // too; an OBJ (flue fast's textured mesh, colour from its atlas) in memory.
      const pipeline::WallOrthoimageSummary s =
          pipeline::RenderWallOrthoimage(*io::OpenMeshFile(*mesh_path), *out_dir, *options);
      context.progress->Finish();
      std::cout << "unwrapped " << s.faces << " faces (" << s.seam_faces
                << " across the seam): axis radius " << s.axis.radius_m << " m, ";
      if (axis_from->empty()) {
        std::cout << 100 * s.fit.inlier_fraction << " % inliers";
      } else {
        std::cout << "axis from " << *axis_from;
      }
      std::cout << "; wall " << s.width_px << " x " << s.height_px << " px at " << s.mm_per_px
                << " mm/px, " << s.tiles_rendered << " GL tiles in " << s.seconds_total
                << " s; wrote " << *out_dir << "/wall.json\n";
      return kExitOk;
    };
  });
}

}  // namespace flue::app
