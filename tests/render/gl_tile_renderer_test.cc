#include "render/gl_tile_renderer.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "reconstruction/unwrap.h"
#include "simulation/chimney.h"
#include "simulation/ground_truth.h"

namespace flue::render {
namespace {

struct Agreement {
  double colour_fraction = 0;  // pixels whose channels all differ by <= 1 level
  double value_max_error = 0;  // where both have a value
  std::size_t coverage_mismatches = 0;
  std::size_t covered = 0;  // pixels with a value in the GL tile
};

Agreement Compare(const TileLayers& gl, const TileLayers& cpu) {
  Agreement a;
  std::size_t close = 0;
  const std::size_t n = static_cast<std::size_t>(gl.colour.total());
  for (int y = 0; y < gl.colour.rows; ++y)
    for (int x = 0; x < gl.colour.cols; ++x) {
      const cv::Vec3b p = gl.colour.at<cv::Vec3b>(y, x), q = cpu.colour.at<cv::Vec3b>(y, x);
      bool ok = true;
      for (int c = 0; c < 3; ++c) ok = ok && std::abs(int{p[c]} - int{q[c]}) <= 1;
      close += ok ? 1 : 0;
      const float u = gl.value.at<float>(y, x), v = cpu.value.at<float>(y, x);
      if (std::isnan(u) != std::isnan(v)) {
        ++a.coverage_mismatches;
      } else if (!std::isnan(u)) {
        ++a.covered;
        a.value_max_error = std::max(a.value_max_error, double{std::abs(u - v)});
      }
    }
  a.colour_fraction = static_cast<double>(close) / static_cast<double>(n);
  return a;
}

// Random overlapping triangles with random colours and depths: interpolation,
// the depth test and edge rules all show.
TEST(GlTileRenderer, MatchesTheCpuReferenceOnOverlappingTriangles) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> where(-0.1, 1.1), depth(-0.5, 0.5);
  std::uniform_int_distribution<int> level(0, 255);
  WallMesh mesh;
  for (int t = 0; t < 300; ++t) {
    const Eigen::Vector2d centre(where(random), where(random));
    for (int k = 0; k < 3; ++k) {
      mesh.uv_m.push_back(centre + 0.1 * Eigen::Vector2d(where(random), where(random)));
      mesh.radial_m.push_back(static_cast<float>(depth(random)));
      mesh.rgb.emplace_back(level(random), level(random), level(random));
      mesh.value.push_back(static_cast<float>(depth(random) * 100));
    }
    mesh.faces.emplace_back(3 * t, 3 * t + 1, 3 * t + 2);
  }
  const WallImage image = FitWallImage(1.0, 0.0, 1.0, 1.25);  // 800 x 800
  const TileGrid grid{800, 600, image.width_px, image.height_px};
  const TileBins bins(mesh, image, grid);
  auto context = CreateGlContext(GlBackend::kOsMesa);
  std::printf("GL: %s\n", context->description().c_str());
  GlTileRenderer renderer(*context, {800, 600});
  for (int r = 0; r < grid.rows(); ++r) {
    const cv::Rect rect = grid.TileRect(0, r);
    const std::vector<TileVertex> vertices = TileVertices(mesh, bins.Faces(0, r), image, rect);
    const Agreement a =
        Compare(renderer.Render(vertices, rect.size()), RasteriseTileCpu(vertices, rect.size()));
    std::printf(
        "tile row %d: %.4f %% of pixels within 1 level, %zu coverage differences, "
        "value error %.2g\n",
        r, 100 * a.colour_fraction, a.coverage_mismatches, a.value_max_error);
    EXPECT_GE(a.colour_fraction, 0.999);
  }
}

// The same with colour from a texture (flue fast's atlas): random texture
// coordinates, magnified and minified, and past the edges (clamped).
TEST(GlTileRenderer, MatchesTheCpuReferenceWithATexture) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> where(-0.1, 1.1), depth(-0.5, 0.5), st(-0.05, 1.05);
  cv::Mat texture(97, 131, CV_8UC3);
  cv::randu(texture, cv::Scalar::all(0), cv::Scalar::all(256));
  WallMesh mesh;
  for (int t = 0; t < 300; ++t) {
    const Eigen::Vector2d centre(where(random), where(random));
    const Eigen::Vector2f tex_centre(static_cast<float>(st(random)),
                                     static_cast<float>(st(random)));
    const float scale = t % 2 == 0 ? 0.05f : 0.5f;
    for (int k = 0; k < 3; ++k) {
      mesh.uv_m.push_back(centre + 0.1 * Eigen::Vector2d(where(random), where(random)));
      mesh.radial_m.push_back(static_cast<float>(depth(random)));
      mesh.value.push_back(0);
      mesh.tex.push_back(tex_centre + scale * Eigen::Vector2f(static_cast<float>(where(random)),
                                                              static_cast<float>(where(random))));
    }
    mesh.faces.emplace_back(3 * t, 3 * t + 1, 3 * t + 2);
  }
  const WallImage image = FitWallImage(1.0, 0.0, 1.0, 1.25);
  const TileGrid grid{800, 600, image.width_px, image.height_px};
  const TileBins bins(mesh, image, grid);
  auto context = CreateGlContext(GlBackend::kOsMesa);
  GlTileRenderer renderer(*context, {800, 600});
  renderer.SetTexture(texture);
  for (int r = 0; r < grid.rows(); ++r) {
    const cv::Rect rect = grid.TileRect(0, r);
    const std::vector<TileVertex> vertices = TileVertices(mesh, bins.Faces(0, r), image, rect);
    const Agreement a = Compare(renderer.Render(vertices, rect.size()),
                                RasteriseTileCpu(vertices, rect.size(), &texture));
    std::printf(
        "textured tile row %d: %.4f %% of pixels within 1 level, %zu coverage differences\n", r,
        100 * a.colour_fraction, a.coverage_mismatches);
    EXPECT_GE(a.colour_fraction, 0.999);
  }
  // Back to vertex colour: grey 128 where the mesh has none.
  renderer.SetTexture({});
  const cv::Rect rect = grid.TileRect(0, 0);
  const std::vector<TileVertex> vertices = TileVertices(mesh, bins.Faces(0, 0), image, rect);
  EXPECT_GE(Compare(renderer.Render(vertices, rect.size()), RasteriseTileCpu(vertices, rect.size()))
                .colour_fraction,
            0.999);
}

// The simulated mock-up's ground-truth wall unwrapped: colour and value
// layers, seam copies included, tile by tile.
TEST(GlTileRenderer, MatchesTheCpuReferenceOnTheUnwrappedMockup) {
  const sim::Chimney chimney(sim::PresetParams("mockup"), {});
  const io::Mesh mesh = sim::WallMesh(chimney, 0.02, {});
  io::ChimneyAxis axis;
  axis.radius_m = 1.8 / std::cos(M_PI / 8);  // between in- and circumradius: irrelevant here
  const recon::UnwrappedMesh unwrapped = recon::UnwrapMesh(mesh, axis);
  WallMesh wall;
  wall.uv_m = unwrapped.uv;
  for (std::size_t i = 0; i < unwrapped.uv.size(); ++i) {
    wall.radial_m.push_back(static_cast<float>(unwrapped.radial_m[i]));
    wall.rgb.push_back(mesh.colors[unwrapped.source_vertex[i]]);
    wall.value.push_back(static_cast<float>(1000 * unwrapped.radial_m[i]));
  }
  wall.faces = unwrapped.faces;
  ASSERT_EQ(wall.Check(), "");
  const WallImage image = FitWallImage(unwrapped.width_m, 0, unwrapped.height_m, 4.0);
  const TileGrid grid{800, 600, image.width_px, image.height_px};
  const TileBins bins(wall, image, grid);
  auto context = CreateGlContext(GlBackend::kOsMesa);
  GlTileRenderer renderer(*context, {800, 600});
  std::size_t pixels = 0;
  double close = 0;
  for (const int c : {0, grid.columns() / 2, grid.columns() - 1}) {  // seam, middle, seam
    const cv::Rect rect = grid.TileRect(c, 1);
    const std::vector<TileVertex> vertices = TileVertices(wall, bins.Faces(c, 1), image, rect);
    const Agreement a =
        Compare(renderer.Render(vertices, rect.size()), RasteriseTileCpu(vertices, rect.size()));
    pixels += rect.area();
    close += a.colour_fraction * rect.area();
    EXPECT_LT(a.value_max_error, 1e-3) << "tile column " << c;
    EXPECT_LE(a.coverage_mismatches, rect.area() / 1000) << "tile column " << c;
    EXPECT_EQ(a.covered, static_cast<std::size_t>(rect.area())) << "the wall has no holes";
  }
  std::printf("mock-up: %.4f %% of %zu pixels within 1 level\n",
              100 * close / static_cast<double>(pixels), pixels);
  EXPECT_GE(close / static_cast<double>(pixels), 0.999);
}

TEST(GlTileRenderer, TilesBeyondTheViewportLimitAreAClearError) {
  auto context = CreateGlContext(GlBackend::kOsMesa);
  try {
    GlTileRenderer renderer(*context, {20000, 600});
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("exceed the GL viewport limit"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace flue::render
