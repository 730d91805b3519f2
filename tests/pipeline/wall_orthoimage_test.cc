#include "pipeline/wall_orthoimage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/tiled_tiff_reader.h"
#include "io/wall_file.h"
#include "render/wall_tiles.h"
#include "simulation/chimney.h"
#include "simulation/ground_truth.h"
#include "tests/support/defect_contrast.h"
#include "tests/support/flight_fixture.h"
#include "vtk/vtk_mesh.h"

namespace flue::pipeline {
namespace {

// A 1 m section of the industrial chimney (cone, ovality, ladder, mortar
// joints) with hand-placed defects: two cracks 2 and 3 mm deep, a carved-out
// brick, a spalled patch, one of them across the seam.
std::vector<sim::Defect> Defects(const sim::ChimneyParams& params) {
  const sim::Chimney plain(params, {});
  std::vector<sim::Defect> defects;
  const auto crack = [&](int id, double theta, double z, double width, double depth) {
    sim::Defect d;
    d.id = id;
    d.type = sim::DefectType::kCrack;
    d.width_m = width;
    d.depth_m = depth;
    const double r = plain.MeanRadius(z);
    for (int k = 0; k <= 5; ++k)
      d.polyline.emplace_back(theta * r + 0.02 * std::sin(k), z + 0.05 * k);
    d.theta_min = (theta * r - 0.02 - width) / r;
    d.theta_max = (theta * r + 0.02 + width) / r;
    d.z_min = z - width;
    d.z_max = z + 0.25 + width;
    d.centre = {theta, z + 0.125};
    defects.push_back(d);
  };
  const auto patch = [&](int id, sim::DefectType type, double theta, double z, double half_w,
                         double half_h, double depth) {
    sim::Defect d;
    d.id = id;
    d.type = type;
    d.depth_m = depth;
    const double r = plain.MeanRadius(z);
    d.theta_min = theta - half_w / r;
    d.theta_max = theta + half_w / r;
    d.z_min = z - half_h;
    d.z_max = z + half_h;
    d.centre = {theta, z};
    defects.push_back(d);
  };
  crack(1, 1.0, 0.3, 0.006, 0.002);
  crack(2, 4.0, 0.5, 0.004, 0.003);
  patch(3, sim::DefectType::kMissingBrick, 2.5, 0.55, 0.11, 0.035, 0.03);
  patch(4, sim::DefectType::kSpalling, 5.2, 0.4, 0.08, 0.06, 0.012);
  patch(5, sim::DefectType::kMissingBrick, 0.01, 0.75, 0.11, 0.035, 0.025);  // across the seam
  return defects;
}

struct Wall {
  WallOrthoimageSummary summary;
  render::WallImage image;
  cv::Mat deviation_mm;
};

Wall Unwrap(const sim::Chimney& chimney, const std::string& dir,
            std::optional<io::ChimneyAxis> axis = {}) {
  const io::Mesh mesh = sim::WallMesh(chimney, 0.004, {});
  WallOrthoimageOptions o;
  o.mm_per_px = 2;
  o.cone = true;
  o.deep_zoom = false;
  o.axis = axis;
  Wall wall;
  wall.summary = RenderWallOrthoimage(mesh, dir, o);
  std::ifstream in(dir + "/wall.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  wall.image.mm_per_px = j.at("mm_per_px");
  wall.image.u_min_m = j.at("u_min_m");
  wall.image.v_max_m = j.at("v_max_m");
  wall.image.width_px = j.at("width_px");
  wall.image.height_px = j.at("height_px");
  io::TiledTiffReader reader(dir + "/deviation_mm.tif");
  wall.deviation_mm = reader.ReadRegion(0, {0, 0, wall.image.width_px, wall.image.height_px});
  return wall;
}

// Where the wall point (theta, z) of the simulator's frame lies in the image,
// through the fitted axis that wall.json records.
Eigen::Vector2d ExpectedPixel(const sim::Chimney& chimney, const Wall& wall, double theta,
                              double z) {
  const io::ChimneyAxis& axis = wall.summary.axis;
  const Eigen::Vector3d q = axis.ChimneyFromWorld() * chimney.PointAt(theta, z);
  double t = std::atan2(q.y(), q.x());
  if (t < 0) t += 2 * M_PI;
  return wall.image.PixelFromUv({t * axis.RadiusAt(q.z()), q.z()});
}

TEST(WallOrthoimage, DefectsAppearWhereTheGroundTruthPutsThem) {
  sim::ChimneyParams params = sim::PresetParams("industrial");
  params.z_min_m = 0;
  params.z_max_m = 1.0;
  const sim::Chimney plain(params, {});
  const sim::Chimney damaged(params, Defects(params));
  io::testing::TempDir dir;
  const Wall after = Unwrap(damaged, dir / "damaged");
  // The undamaged wall on the same pixel grid, through the axis wall.json records.
  const Wall before = Unwrap(plain, dir / "plain", io::ReadWallAxis(dir / "damaged/wall.json"));
  std::printf("wall %d x %d px, axis radius %.4f m, taper %.5f, deviation CG %d iterations\n",
              after.image.width_px, after.image.height_px, after.summary.axis.radius_m,
              after.summary.axis.taper, after.summary.deviation.cg_iterations);
  ASSERT_EQ(before.image.width_px, after.image.width_px);
  ASSERT_EQ(before.image.height_px, after.image.height_px);
  cv::Mat change = after.deviation_mm - before.deviation_mm;
  // The measure: each defect's centre within 2 px + 5 mm of where it
  // should be; its extent within that plus one mesh spacing (4 mm), the
  // ground-truth mesh's sampling of the defect's edge.
  const double centre_px = 2 + 5 / after.image.mm_per_px;
  const double edge_px = centre_px + 4 / after.image.mm_per_px;
  const int width_px = after.image.width_px;
  for (const sim::Defect& d : damaged.defects()) {
    // Expected box; a defect across the seam reaches below x = 0.
    Eigen::Vector2d lo = ExpectedPixel(damaged, after, d.theta_min, d.z_max);
    const Eigen::Vector2d hi = ExpectedPixel(damaged, after, d.theta_max, d.z_min);
    if (lo.x() > hi.x()) lo.x() -= width_px;
    // Pixels whose deviation rose by half the defect's depth, near the box; a
    // part past the seam is moved back by the image width.
    const double threshold_mm = 0.5 * 1000 * d.depth_m;
    std::vector<cv::Point> on;
    for (const int shift : {0, width_px}) {
      const cv::Rect window =
          cv::Rect(
              cv::Point(static_cast<int>(lo.x()) + shift - 25, static_cast<int>(lo.y()) - 25),
              cv::Point(static_cast<int>(hi.x()) + shift + 25, static_cast<int>(hi.y()) + 25)) &
          cv::Rect(0, 0, width_px, after.image.height_px);
      if (window.empty()) continue;
      std::vector<cv::Point> part;
      cv::findNonZero(change(window) > threshold_mm, part);
      for (const cv::Point& p : part) on.push_back(p + window.tl() - cv::Point(shift, 0));
    }
    ASSERT_FALSE(on.empty()) << "defect " << d.id << " not visible";
    const cv::Rect found = cv::boundingRect(on);
    const Eigen::Vector2d found_centre(found.x + found.width / 2.0, found.y + found.height / 2.0);
    const Eigen::Vector2d expected_centre = (lo + hi) / 2;
    std::printf(
        "defect %d (%s, %.0f mm deep): centre off by %.1f px; box x %.1f-%.1f y %.1f-%.1f, "
        "found x %d-%d y %d-%d\n",
        d.id, sim::ToString(d.type), 1000 * d.depth_m, (found_centre - expected_centre).norm(),
        lo.x(), hi.x(), lo.y(), hi.y(), found.x, found.br().x, found.y, found.br().y);
    EXPECT_LE((found_centre - expected_centre).norm(), centre_px) << "defect " << d.id;
    EXPECT_NEAR(found.x, lo.x(), edge_px) << "defect " << d.id;
    EXPECT_NEAR(found.br().x, hi.x(), edge_px) << "defect " << d.id;
    EXPECT_NEAR(found.y, lo.y(), edge_px) << "defect " << d.id;
    EXPECT_NEAR(found.br().y, hi.y(), edge_px) << "defect " << d.id;

    if (d.type != sim::DefectType::kCrack) continue;
    const cv::Rect window = (found + cv::Size(50, 50)) - cv::Point(25, 25);
    // The crack against the brick faces around it (the plain wall's deviation
    // below 2 mm: not a joint).
    std::vector<double> crack, background;
    for (int y = window.y; y < window.br().y; ++y)
      for (int x = window.x; x < window.br().x; ++x) {
        const double dev = after.deviation_mm.at<float>(y, x);
        if (change.at<float>(y, x) > threshold_mm) {
          crack.push_back(dev);
        } else if (std::abs(before.deviation_mm.at<float>(y, x)) < 2 &&
                   std::abs(change.at<float>(y, x)) < 0.1) {
          background.push_back(dev);
        }
      }
    ASSERT_GT(background.size(), 1000u);
    cv::Scalar mean, sigma;
    cv::meanStdDev(background, mean, sigma);
    std::nth_element(crack.begin(), crack.begin() + crack.size() / 2, crack.end());
    const double signal = crack[crack.size() / 2] - mean[0];
    std::printf(
        "  crack median %+.2f mm over the brick faces, background sigma %.2f mm: %.1f sigma\n",
        signal, sigma[0], signal / sigma[0]);
    EXPECT_GE(signal, 3 * sigma[0]) << "defect " << d.id;
  }
}

// The defect measure the fast and dense tests use, on the octagonal mock-up's
// true wall: every defect stands out there, next to a corner too.
TEST(WallOrthoimage, GroundTruthDefectsStandOutOnTheMockup) {
  const sim::ChimneyParams params = sim::PresetParams("mockup");
  const sim::Chimney chimney(params, sim::GenerateDefects(params, 9, 7));
  io::testing::TempDir dir;
  sim::WriteDefectsJson(dir / "defects.json", chimney);
  WallOrthoimageOptions o;
  o.mm_per_px = 2;
  o.deep_zoom = false;
  o.axis = io::testing::TrueAxis(chimney.MeanRadius(2.0));
  RenderWallOrthoimage(sim::WallMesh(chimney, 0.003, {}), dir / "wall", o);
  for (const io::testing::DefectContrast& d :
       io::testing::DefectContrasts(dir / "wall", dir / "defects.json")) {
    std::printf(
        "  defect %d (%s, %.1f mm deep, %.1f mm wide): %.0f %% covered, %+.2f mm against "
        "sigma %.2f mm = %.1f sigma\n",
        d.id, d.type.c_str(), d.depth_mm, d.width_mm, 100 * d.covered, d.signal_mm, d.sigma_mm,
        d.Sigmas());
    EXPECT_GT(d.covered, 0.99);
    EXPECT_GE(d.signal_mm, 3 * d.sigma_mm) << "defect " << d.id;
  }
}

TEST(WallOrthoimage, BadInputIsAClearError) {
  io::testing::TempDir dir;
  io::Mesh empty;
  EXPECT_THROW(RenderWallOrthoimage(empty, dir / "x", {}), InputError);
  io::Mesh cloud;  // map_points.ply given by mistake: points, no faces
  cloud.vertices.assign(30, Eigen::Vector3f(1, 0, 0));
  try {
    RenderWallOrthoimage(cloud, dir / "y", {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("point cloud"), std::string::npos) << e.what();
  }
  WallOrthoimageOptions o;
  o.mm_per_px = 0;
  EXPECT_EQ(o.Check(), "--mm-per-px must be positive");
  o.mm_per_px = 2;
  o.tile = {8, 8};
  EXPECT_EQ(o.Check(), "tiles must be at least 16 x 16 px");
}

// The same wall through the PLY read in small blocks from disk as from memory:
// a mesh larger than memory takes the same path.
TEST(WallOrthoimage, AMeshStreamedFromDiskGivesTheSameWall) {
  sim::ChimneyParams params = sim::PresetParams("industrial");
  params.z_min_m = 0;
  params.z_max_m = 1.0;
  const io::Mesh mesh = sim::WallMesh(sim::Chimney(params, {}), 0.01, {});
  io::testing::TempDir dir;
  io::WritePly(dir / "wall.ply", mesh);
  WallOrthoimageOptions o;
  o.mm_per_px = 4;
  o.tile = {300, 100};  // several rows of tiles
  o.deep_zoom = false;
  const WallOrthoimageSummary memory = RenderWallOrthoimage(mesh, dir / "memory", o);
  const WallOrthoimageSummary disk =
      RenderWallOrthoimage(io::PlyMeshBlocks(dir / "wall.ply", 777), dir / "disk", o);
  EXPECT_EQ(disk.seam_faces, memory.seam_faces);
  EXPECT_GT(memory.seam_faces, 0u);
  EXPECT_FALSE(std::filesystem::exists(dir / "disk/.rows"));  // temporary files removed
  for (const char* layer : {"colour.tif", "deviation_mm.tif"}) {
    io::TiledTiffReader a(dir / "memory/" + layer), b(dir / "disk/" + layer);
    const cv::Rect all(0, 0, memory.width_px, memory.height_px);
    const cv::Mat x = a.ReadRegion(0, all), y = b.ReadRegion(0, all);
    EXPECT_EQ(cv::norm(x != y, cv::NORM_L1), cv::norm(x != x, cv::NORM_L1)) << layer;  // NaN != NaN
    if (x.type() == CV_32FC1) {
      cv::Mat valid = x == x;
      EXPECT_GT(cv::countNonZero(valid), all.area() * 9 / 10);
    }
  }
}

// With `vtp`, the mesh goes to ParaView with each vertex's deviation: the same
// mesh, streamed from disk or not, and deviations that match the wall image's.
TEST(WallOrthoimage, TheVtpCarriesEachVertexDeviation) {
  sim::ChimneyParams params = sim::PresetParams("industrial");
  params.z_min_m = 0;
  params.z_max_m = 0.6;
  const io::Mesh mesh = sim::WallMesh(sim::Chimney(params, {}), 0.01, {});
  io::testing::TempDir dir;
  io::WritePly(dir / "wall.ply", mesh);
  WallOrthoimageOptions o;
  o.mm_per_px = 4;
  o.deep_zoom = false;
  o.vtp = true;
  RenderWallOrthoimage(io::PlyMeshBlocks(dir / "wall.ply", 777), dir / "wall", o);
  std::vector<vtk::PointScalar> scalars;
  const io::Mesh back = vtk::ReadVtp(dir / "wall/wall.vtp", &scalars);
  EXPECT_EQ(back.vertices.size(), mesh.vertices.size());
  EXPECT_EQ(back.faces.size(), mesh.faces.size());
  EXPECT_EQ(back.colors.size(), mesh.colors.size());
  ASSERT_EQ(scalars.size(), 1u);
  EXPECT_EQ(scalars[0].name, "deviation_mm");
  ASSERT_EQ(scalars[0].values.size(), mesh.vertices.size());
  // The same deviations as the wall image's: their medians of |deviation|
  // agree (the image interpolates between vertices), a few millimetres of
  // relief (the ladder and its brackets stand out beyond that).
  std::vector<float> vertex_abs;
  for (const float v : scalars[0].values) {
    ASSERT_TRUE(std::isfinite(v));
    vertex_abs.push_back(std::abs(v));
  }
  io::TiledTiffReader tif(dir / "wall/deviation_mm.tif");
  const cv::Mat image = tif.ReadRegion(0, cv::Rect(cv::Point(0, 0), tif.LevelSize(0)));
  std::vector<float> pixel_abs;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x)
      if (const float v = image.at<float>(y, x); std::isfinite(v)) pixel_abs.push_back(std::abs(v));
  ASSERT_GT(pixel_abs.size(), 1000u);
  const auto median = [](std::vector<float> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const float vertex_median = median(vertex_abs), pixel_median = median(pixel_abs);
  std::printf("|deviation| median: vertices %.2f mm, pixels %.2f mm\n", vertex_median,
              pixel_median);
  EXPECT_GT(vertex_median, 0.2f);
  EXPECT_LT(vertex_median, 10.0f);
  EXPECT_NEAR(vertex_median, pixel_median, 0.5f + 0.2f * pixel_median);
}

// A textured mesh (flue fast's mesh_textured.obj) takes its colour from the
// texture, not from its vertices: a cylinder whose texture coordinates are
// its own (theta, height) unwraps into the texture itself.
TEST(WallOrthoimage, ATexturedMeshTakesItsColourFromTheTexture) {
  sim::ChimneyParams params = sim::PresetParams("white");  // a plain cylinder, r = 1.8 m
  params.z_max_m = 0.6;
  io::Mesh mesh = sim::WallMesh(sim::Chimney(params, {}), 0.01, {});
  io::testing::TempDir dir;
  cv::Mat texture(300, 1131, CV_8UC3);
  for (int y = 0; y < texture.rows; ++y)
    for (int x = 0; x < texture.cols; ++x)
      texture.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(40 + 160 * x / texture.cols),
                                              static_cast<uchar>(30 + 190 * y / texture.rows),
                                              static_cast<uchar>(128 + 100 * std::sin(x / 60.0)));
  ASSERT_TRUE(cv::imwrite(dir / "atlas.png", texture));
  mesh.texture = dir / "atlas.png";
  for (const Eigen::Vector3i& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& p = mesh.vertices[f[k]];
      double theta = std::atan2(p.y(), p.x());
      if (theta < 0) theta += 2 * M_PI;
      mesh.corner_uv.emplace_back(static_cast<float>(theta / (2 * M_PI)),
                                  static_cast<float>(p.z() / params.z_max_m));  // vt: y up
    }
  WallOrthoimageOptions o;
  o.mm_per_px = 10;
  o.deep_zoom = false;
  o.axis = io::testing::TrueAxis(1.8);
  const WallOrthoimageSummary s = RenderWallOrthoimage(mesh, dir / "wall", o);
  const cv::Mat colour =
      io::TiledTiffReader(dir / "wall/colour.tif").ReadRegion(0, {0, 0, s.width_px, s.height_px});
  cv::Mat expected;
  cv::resize(texture, expected, colour.size(), 0, 0, cv::INTER_LINEAR);
  // Away from the seam, whose faces span the texture's width.
  const cv::Rect inner(3, 1, colour.cols - 6, colour.rows - 2);
  cv::Mat difference;
  cv::absdiff(colour(inner), expected(inner), difference);
  const double mean = cv::mean(difference.reshape(1))[0];
  std::printf("textured wall %d x %d px: mean |colour - texture| %.2f levels\n", s.width_px,
              s.height_px, mean);
  EXPECT_LT(mean, 3.0);  // JPEG
  std::ifstream in(dir / "wall/wall.json");
  EXPECT_EQ(nlohmann::json::parse(in)["mesh"]["texture"], dir / "atlas.png");
}

TEST(WallOrthoimage, BadVerticesAndFacesAreNamed) {
  sim::ChimneyParams params = sim::PresetParams("industrial");
  params.z_min_m = 0;
  params.z_max_m = 0.5;
  io::Mesh mesh = sim::WallMesh(sim::Chimney(params, {}), 0.05, {});
  io::testing::TempDir dir;
  const auto message = [&](const io::Mesh& m) {
    try {
      RenderWallOrthoimage(io::MeshInMemory(m), dir / "x", {});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  io::Mesh nan = mesh;
  nan.vertices[5].y() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(message(nan).find("vertex 5 is not finite"), std::string::npos) << message(nan);
  io::Mesh dangling = mesh;
  dangling.faces[2][1] = static_cast<int>(mesh.vertices.size());
  EXPECT_NE(message(dangling).find("face 2 refers to a vertex that does not exist"),
            std::string::npos)
      << message(dangling);
  // Not a chimney: a flat wall. The message gives the residual.
  io::Mesh flat;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j)
      flat.vertices.emplace_back(0.1f * static_cast<float>(i), 0.0f, 0.1f * static_cast<float>(j));
  for (int i = 0; i + 1 < 40; ++i)
    for (int j = 0; j + 1 < 40; ++j)
      flat.faces.emplace_back(i * 40 + j, i * 40 + j + 1, i * 40 + j + 40);
  const std::string fit = message(flat);
  EXPECT_NE(fit.find("fit no cylinder"), std::string::npos) << fit;
  EXPECT_NE(fit.find("RMS radial residual"), std::string::npos) << fit;
}

}  // namespace
}  // namespace flue::pipeline
