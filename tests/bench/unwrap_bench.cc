// Wall tile rendering speed: the GL renderer (OSMesa's llvmpipe here; a GPU on
// a desktop) against the CPU reference rasteriser on the same tiles in the same
// run, and the whole `flue unwrap` job on a ground-truth mesh.
//
//   build/tests/bench/flue_bench_unwrap [MESH.ply]   (default: a simulated 15 m brick chimney)

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/render/gl_tile_renderer.h"
#include "app/render/wall_tiles.h"
#include "app/wall_orthoimage.h"
#include "io/mesh.h"
#include "io/stopwatch.h"
#include "reconstruction/unwrap.h"
#include "simulation/chimney.h"
#include "simulation/ground_truth.h"

namespace {

using Clock = std::chrono::steady_clock;
}  // namespace

int main(int argc, char** argv) {
  using namespace flue;
  io::Mesh mesh;
  if (argc > 1) {
    mesh = io::ReadPly(argv[1]);
  } else {
    const sim::Chimney chimney(sim::PresetParams("industrial"), {});
    mesh = sim::WallMesh(chimney, 0.01, {});
  }
  std::printf("mesh: %zu vertices, %zu faces\n", mesh.vertices.size(), mesh.faces.size());

  // Tiles alone: the same vertices through GL and through the CPU reference.
  recon::ChimneyAxis axis;
  axis.radius_m = 2.75;
  const recon::UnwrappedMesh unwrapped = recon::UnwrapMesh(mesh, axis);
  render::WallMesh wall;
  wall.uv_m = unwrapped.uv;
  wall.faces = unwrapped.faces;
  for (std::size_t i = 0; i < unwrapped.uv.size(); ++i) {
    wall.radial_m.push_back(static_cast<float>(unwrapped.radial_m[i]));
    wall.value.push_back(static_cast<float>(1000 * unwrapped.radial_m[i]));
  }
  const render::WallImage image = render::FitWallImage(unwrapped.width_m, 0, 2.0, 2.0);
  const render::TileGrid grid{800, 600, image.width_px, image.height_px};
  const render::TileBins bins(wall, image, grid);
  auto context = render::CreateGlContext(render::GlBackend::kOsMesa);
  render::GlTileRenderer renderer(*context, {800, 600});
  double gl_s = 0, cpu_s = 0, pixels = 0;
  for (int r = 0; r < grid.rows(); ++r)
    for (int c = 0; c < grid.columns(); ++c) {
      const cv::Rect rect = grid.TileRect(c, r);
      const auto vertices = render::TileVertices(wall, bins.Faces(c, r), image, rect);
      auto t = Clock::now();
      renderer.Render(vertices, rect.size());
      gl_s += SecondsSince(t);
      t = Clock::now();
      render::RasteriseTileCpu(vertices, rect.size());
      cpu_s += SecondsSince(t);
      pixels += rect.area();
    }
  std::printf(
      "tiles (lowest 2 m at 2 mm/px, %.1f Mpx, %s): GL %.1f Mpx/s, CPU reference %.1f "
      "Mpx/s, GL/CPU speed ratio %.2f\n",
      pixels / 1e6, context->description().c_str(), pixels / 1e6 / gl_s, pixels / 1e6 / cpu_s,
      cpu_s / gl_s);

  // The whole job.
  const std::string out = (std::filesystem::temp_directory_path() / "flue_bench_unwrap").string();
  app::WallOrthoimageOptions o;
  o.mm_per_px = 4;
  o.cone = true;
  const auto t = Clock::now();
  const app::WallOrthoimageSummary s = app::RenderWallOrthoimage(mesh, out, o);
  std::printf(
      "flue unwrap at 4 mm/px: %d x %d px, %.1f s (fit %.1f, deviation %.1f, render and "
      "write %.1f)\n",
      s.width_px, s.height_px, SecondsSince(t), s.seconds_fit, s.seconds_deviation,
      s.seconds_render);
  std::filesystem::remove_all(out);
  return 0;
}
