// The fast wall's texture: the paper's keyframe choice per face, and the seam
// levelling that takes each keyframe's exposure out, on a wall of one albedo
// (so every colour step in the atlas is the images', none the wall's).

#include "reconstruction/texture.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "io/camera.h"
#include "reconstruction/height_field_mesh.h"

namespace flue::recon {
namespace {

struct Scene {
  io::Mesh mesh;
  HeightFieldMeshSummary grid;
  std::vector<Keyframe> keyframes;
  io::Camera cam0{320, 240, {200, 200, 159.5, 119.5}};
  std::vector<double> exposure;  // per keyframe
};

// 1.2 rad of a 2 m cylinder 1 m tall; four keyframes 1.2 m from it, looking
// out, 0.3 rad apart, each with its own exposure.
Scene MakeScene(const std::vector<double>& exposure) {
  Scene s;
  std::vector<Eigen::Vector3d> points;
  for (double t = 0; t <= 1.2; t += 0.005)
    for (double z = 0; z <= 1.0; z += 0.01)
      points.emplace_back(2 * std::cos(t), 2 * std::sin(t), z);
  HeightFieldMeshOptions o;
  o.cone = false;
  o.section_profile = false;
  s.mesh = HeightFieldMesh(points, {}, o, &s.grid);
  for (std::size_t k = 0; k < exposure.size(); ++k) {
    const double t = 0.15 + 0.3 * static_cast<double>(k);
    Keyframe f;
    Eigen::Matrix3d r;
    const Eigen::Vector3d z(std::cos(t), std::sin(t), 0), y(0, 0, -1);
    r << y.cross(z), y, z;
    f.world_from_cam0.linear() = r;
    f.world_from_cam0.translation() = Eigen::Vector3d(0.8 * std::cos(t), 0.8 * std::sin(t), 0.5);
    s.keyframes.push_back(f);
  }
  s.exposure = exposure;
  return s;
}

// A wall of one albedo (BGR 140, 120, 100) through keyframe k's exposure and
// a lens that darkens to 75 % at the corners; `devignetted`: as a correction
// of the lens (flue devignette's) gives it back. The paper's keyframe choice
// takes faces from far off the optical axis too (the projection grows there),
// so without the correction seams fall between very different parts of two
// images: 11 % steps at one exposure.
cv::Mat Image(const Scene& s, int k, bool devignetted = true) {
  cv::Mat image(s.cam0.height(), s.cam0.width(), CV_8UC3);
  const double half_diagonal = std::hypot(160.0, 120.0);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const double r = std::hypot(x - 159.5, y - 119.5) / half_diagonal;
      const double g =
          s.exposure[static_cast<std::size_t>(k)] * (devignetted ? 1 : 1 - 0.25 * r * r);
      image.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(140 * g), cv::saturate_cast<uchar>(120 * g),
                    cv::saturate_cast<uchar>(100 * g));
    }
  return image;
}

// Measured on the atlas itself: the median relative brightness step between
// horizontally neighbouring cells textured from different keyframes (each
// cell's two faces from one keyframe), and how many such pairs there are.
std::pair<double, int> AtlasSeamStep(const Scene& s, const TexturedWall& t, int k) {
  const int columns = s.grid.grid_columns, rows = s.grid.grid_rows;
  std::vector<int> cell_keyframe(static_cast<std::size_t>(columns * rows), -2);
  for (std::size_t f = 0; f + 1 < s.mesh.faces.size(); f += 2) {
    const Eigen::Vector2i c = s.grid.face_cell[f];
    if (t.face_keyframe[f] == t.face_keyframe[f + 1] && t.face_keyframe[f] >= 0)
      cell_keyframe[static_cast<std::size_t>(c.y() * columns + c.x())] = t.face_keyframe[f];
  }
  const auto mean = [&](int i, int j) {
    const int y0 = t.atlas.rows - (j + 1) * k;
    const cv::Scalar m = cv::mean(t.atlas(cv::Rect(i * k, y0, k, k)));
    return (m[0] + m[1] + m[2]) / 3;
  };
  std::vector<double> steps;
  for (int j = 0; j + 1 < rows; ++j)
    for (int i = 0; i + 1 < columns; ++i) {
      const int a = cell_keyframe[static_cast<std::size_t>(j * columns + i)];
      const int b = cell_keyframe[static_cast<std::size_t>(j * columns + i + 1)];
      if (a < 0 || b < 0 || a == b) continue;
      const double x = mean(i, j), y = mean(i + 1, j);
      steps.push_back(std::abs(x - y) / (0.5 * (x + y)));
    }
  if (steps.empty()) return {0, 0};
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2),
                   steps.end());
  return {steps[steps.size() / 2], static_cast<int>(steps.size())};
}

TEST(Texture, SeamLevellingTakesEachKeyframesExposureOut) {
  const Scene s = MakeScene({0.8, 1.0, 1.25, 0.9});
  const ColourImageSource images = [&](int k) { return Image(s, k); };
  TextureOptions o;
  o.level_seams = false;
  const TexturedWall raw = TextureWall(s.mesh, s.grid, s.keyframes, s.cam0, images, o);
  o.level_seams = true;
  const TexturedWall levelled = TextureWall(s.mesh, s.grid, s.keyframes, s.cam0, images, o);
  // Every keyframe textures some of the wall.
  for (int k = 0; k < 4; ++k)
    EXPECT_GT(std::count(levelled.face_keyframe.begin(), levelled.face_keyframe.end(), k), 100);
  const auto [before, seams_before] = AtlasSeamStep(s, raw, o.texels_per_cell);
  const auto [after, seams] = AtlasSeamStep(s, levelled, o.texels_per_cell);
  ASSERT_GT(seams, 20);  // three seams down the wall's height
  EXPECT_EQ(seams, seams_before);
  EXPECT_GT(before, 0.1);  // exposures 10-25 % apart
  EXPECT_LE(after, 0.02);  // the goal: 2 %
  EXPECT_GT(levelled.seam_samples, 50u);
  EXPECT_LE(levelled.seam_step_after, 0.02);
  // The gains undo the exposures up to one common factor (their mean is 1).
  const double common = levelled.keyframe_gain[1][1] * 1.0;
  EXPECT_NEAR(levelled.keyframe_gain[0][1] * 0.8, common, 0.02 * common);
  EXPECT_NEAR(levelled.keyframe_gain[2][1] * 1.25, common, 0.02 * common);
  EXPECT_NEAR(levelled.keyframe_gain[3][1] * 0.9, common, 0.02 * common);
  std::printf(
      "seam step: %.1f %% before, %.1f %% after levelling (%d seam cell pairs, %zu samples)\n",
      100 * before, 100 * after, seams, levelled.seam_samples);
}

TEST(Texture, LevellingCannotStandInForDevignetting) {
  const Scene s = MakeScene({1.0, 1.0, 1.0, 1.0});
  const TexturedWall t = TextureWall(s.mesh, s.grid, s.keyframes, s.cam0,
                                     [&](int k) { return Image(s, k, false); }, {});
  EXPECT_GT(AtlasSeamStep(s, t, 8).first, 0.05);
}

TEST(Texture, OneExposureIsLeftAlone) {
  const Scene s = MakeScene({1.0, 1.0, 1.0, 1.0});
  const TexturedWall t =
      TextureWall(s.mesh, s.grid, s.keyframes, s.cam0, [&](int k) { return Image(s, k); }, {});
  for (const Eigen::Vector3d& g : t.keyframe_gain) EXPECT_NEAR(g.maxCoeff(), 1, 0.01);
  EXPECT_LE(AtlasSeamStep(s, t, 8).first, 0.02);
}

}  // namespace
}  // namespace flue::recon
