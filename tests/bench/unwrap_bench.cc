// Wall tile rendering speed: the GL renderer (OSMesa's llvmpipe here; a GPU on
// a desktop) against the CPU reference rasteriser on the same tiles in the same
// run, and the whole `flue unwrap` job on a ground-truth mesh. Then the paper's
// scale: a 228 Mpx (19000 x 12000) colour + deviation wall from a 20M-face mesh
// streamed from disk, its peak RSS measured in a process of its own, and the
// naive way (every triangle submitted for every tile) timed on the same tiles.
//
//   build/tests/bench/flue_bench_unwrap [MESH.ply]   (default: a simulated 15 m brick chimney)
//   build/tests/bench/flue_bench_unwrap --paper      (the paper's scale alone; minutes, ~3 GB
//                                                     of temporary files under /tmp)

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "io/mesh.h"
#include "io/stopwatch.h"
#include "io/wall_file.h"
#include "pipeline/wall_orthoimage.h"
#include "reconstruction/unwrap.h"
#include "render/gl_tile_renderer.h"
#include "render/wall_tiles.h"
#include "simulation/chimney.h"
#include "simulation/ground_truth.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

// The unwrapped mesh as the tile renderers take it, its radial offset (mm) as the value.
flue::render::WallMesh ToWallMesh(const flue::recon::UnwrappedMesh& unwrapped) {
  flue::render::WallMesh wall;
  wall.uv_m = unwrapped.uv;
  wall.faces = unwrapped.faces;
  for (std::size_t i = 0; i < unwrapped.uv.size(); ++i) {
    wall.radial_m.push_back(static_cast<float>(unwrapped.radial_m[i]));
    wall.value.push_back(static_cast<float>(1000 * unwrapped.radial_m[i]));
  }
  return wall;
}

// Runs `work` in a fresh process, so that its peak RSS is its own.
bool InChild(const std::function<void()>& work) {
  std::fflush(stdout);
  const pid_t child = fork();
  if (child == 0) {
    std::ofstream("/proc/self/clear_refs") << "5";  // peak RSS from here (Linux >= 4.0)
    try {
      work();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      std::_Exit(1);
    }
    std::fflush(stdout);
    std::_Exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// The paper's scale (Nieuwenhuisen et al.: a 19,000 x 12,000 px wall from a
// 161M-face mesh in 800 x 600 tiles).
int PaperScale() {
  using namespace flue;
  const fs::path tmp = fs::temp_directory_path();
  const std::string ply = (tmp / "flue_bench_unwrap_paper.ply").string();
  const std::string out = (tmp / "flue_bench_unwrap_paper").string();
  constexpr int kWidthPx = 19000;
  // 10.9 m of the industrial chimney (17.3 m round) at 19000 px is 12000 px
  // high; 4.3 mm vertex spacing gives 20.4M faces.
  if (!fs::exists(ply) || io::ReadPlyCounts(ply).faces < 20'000'000) {
    const bool made = InChild([&] {
      const auto t = Clock::now();
      sim::ChimneyParams params = sim::PresetParams("industrial");
      params.z_max_m = 10.9;
      const io::Mesh mesh = sim::WallMesh(sim::Chimney(params, {}), 0.0043, {});
      io::WritePly(ply, mesh);
      std::printf("paper scale: wrote %s (%zu vertices, %zu faces) in %.1f s\n", ply.c_str(),
                  mesh.vertices.size(), mesh.faces.size(), SecondsSince(t));
    });
    if (!made) return 1;
  }
  const io::PlyCounts counts = io::ReadPlyCounts(ply);
  std::printf("paper scale: %s, %zu vertices, %zu faces, %.0f MB on disk\n", ply.c_str(),
              counts.vertices, counts.faces, static_cast<double>(fs::file_size(ply)) / 1e6);
  pipeline::WallOrthoimageSummary job;
  const bool ran = InChild([&] {
    pipeline::WallOrthoimageOptions o;
    o.width_px = kWidthPx;
    o.cone = true;
    const auto t = Clock::now();
    const pipeline::WallOrthoimageSummary s =
        pipeline::RenderWallOrthoimage(io::PlyMeshBlocks(ply), out, o);
    const double seconds = SecondsSince(t), mpx = s.width_px * 1e-6 * s.height_px;
    std::printf(
        "flue unwrap, streamed from disk: %d x %d px = %.1f Mpx at %.3f mm/px, colour + "
        "deviation, TIFF + Deep Zoom: %.1f s (fit %.1f, deviation %.1f, bins + render + write "
        "%.1f), %.2f Mpx/s, %zu GL tiles, peak RSS %.0f MB (goal <= 4096)\n",
        s.width_px, s.height_px, mpx, s.mm_per_px, seconds, s.seconds_fit, s.seconds_deviation,
        s.seconds_render, mpx / seconds, s.tiles_rendered, PeakRssMb());
  });
  if (!ran) return 1;
  // The naive way on three tiles of the same wall: the whole mesh submitted for
  // each, against the tile's own bin.
  const bool naive = InChild([&] {
    const io::Mesh mesh = io::ReadPly(ply);
    const io::ChimneyAxis axis = io::ReadWallAxis(out + "/wall.json");
    const recon::UnwrappedMesh unwrapped = recon::UnwrapMesh(mesh, axis);
    const render::WallMesh wall = ToWallMesh(unwrapped);
    double v_min = 0, v_max = 0;
    for (const Eigen::Vector2d& uv : wall.uv_m) {
      v_min = std::min(v_min, uv.y());
      v_max = std::max(v_max, uv.y());
    }
    const render::WallImage image =
        render::FitWallImage(unwrapped.width_m, v_min, v_max, 1000 * unwrapped.width_m / kWidthPx);
    const render::TileGrid grid{800, 600, image.width_px, image.height_px};
    const render::TileBins bins(wall, image, grid);
    std::vector<std::uint32_t> all(wall.faces.size());
    for (std::size_t f = 0; f < all.size(); ++f) all[f] = static_cast<std::uint32_t>(f);
    auto context = render::CreateGlContext(render::GlBackend::kOsMesa);
    render::GlTileRenderer renderer(*context, {800, 600});
    double naive_s = 0, binned_s = 0;
    constexpr int kTiles = 3;
    for (int k = 0; k < kTiles; ++k) {
      const int c = grid.columns() * (k + 1) / (kTiles + 1), r = grid.rows() / 2;
      const cv::Rect rect = grid.TileRect(c, r);
      auto t = Clock::now();
      renderer.Render(render::TileVertices(wall, bins.Faces(c, r), image, rect), rect.size());
      binned_s += SecondsSince(t);
      t = Clock::now();
      renderer.Render(render::TileVertices(wall, all, image, rect), rect.size());
      naive_s += SecondsSince(t);
    }
    const int tiles = grid.columns() * grid.rows();
    std::printf(
        "naive way, every one of the %zu triangles submitted for each tile: %.2f s per tile "
        "against %.4f s binned (ratio %.0f); all %d tiles once: %.0f s naive, %.1f s binned\n",
        wall.faces.size(), naive_s / kTiles, binned_s / kTiles, naive_s / binned_s, tiles,
        naive_s / kTiles * tiles, binned_s / kTiles * tiles);
  });
  fs::remove_all(out);
  return naive ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace flue;
  if (argc > 1 && std::string(argv[1]) == "--paper") return PaperScale();
  io::Mesh mesh;
  if (argc > 1) {
    mesh = io::ReadPly(argv[1]);
  } else {
    const sim::Chimney chimney(sim::PresetParams("industrial"), {});
    mesh = sim::WallMesh(chimney, 0.01, {});
  }
  std::printf("mesh: %zu vertices, %zu faces\n", mesh.vertices.size(), mesh.faces.size());

  // Tiles alone: the same vertices through GL and through the CPU reference.
  io::ChimneyAxis axis;
  axis.radius_m = 2.75;
  const recon::UnwrappedMesh unwrapped = recon::UnwrapMesh(mesh, axis);
  const render::WallMesh wall = ToWallMesh(unwrapped);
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
  pipeline::WallOrthoimageOptions o;
  o.mm_per_px = 4;
  o.cone = true;
  const auto t = Clock::now();
  const pipeline::WallOrthoimageSummary s = pipeline::RenderWallOrthoimage(mesh, out, o);
  std::printf(
      "flue unwrap at 4 mm/px: %d x %d px, %.1f s (fit %.1f, deviation %.1f, render and "
      "write %.1f)\n",
      s.width_px, s.height_px, SecondsSince(t), s.seconds_fit, s.seconds_deviation,
      s.seconds_render);
  std::filesystem::remove_all(out);
  mesh = {};
  return PaperScale();
}
