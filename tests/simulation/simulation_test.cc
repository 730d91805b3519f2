#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/flight_check.h"
#include "io/pose_file.h"
#include "simulation/chimney.h"
#include "simulation/flight_path.h"
#include "simulation/noise.h"
#include "simulation/renderer.h"
#include "simulation/rig.h"
#include "simulation/simulator.h"
#include "tests/support/flight_fixture.h"

namespace flue::sim {
namespace {

namespace fs = std::filesystem;
using io::testing::TempDir;

struct Scene {
  Chimney chimney;
  std::vector<io::CameraCalibration> rig;
  HelixPath path;
  Scene(const std::string& preset, int width, int height)
      : Scene(PresetParams(preset), width, height) {}
  Scene(const ChimneyParams& params, int width, int height)
      : chimney(params, {}), rig(SimulatedRig({width, height, 0.2, 10})), path(chimney, [&] {
          HelixOptions h;
          h.vertical_fov_rad = VerticalFovRad(rig[0].camera);
          return h;
        }()) {}
  Eigen::Isometry3d WorldFromCam(int c, double t) const {
    return path.WorldFromBody(t) * rig[c].cam_from_body.inverse();
  }
  cv::Mat Render(int c, double t, bool vignetting = true, const cv::Rect& region = {},
                 int supersample = 1) const {
    ImageFormation f;
    f.noise = false;
    f.vignetting = vignetting;
    f.region = region;
    f.supersample = supersample;
    const RayTable rays(rig[c].camera);
    const cv::Mat gain =
        SimulatedVignetting(rig)[c].GainImage(rig[c].camera.width(), rig[c].camera.height());
    return ToSensorImage(RenderLinear(
                             chimney, rays, [&](double) { return WorldFromCam(c, t); }, f, gain),
                         f, 0);
  }
};

// The brick at `look_at`: the corner of its face where the top and the leading
// (smaller theta) edges meet, in the chimney frame. Seen from below and from the
// larger-theta side, neither edge shows the brick's side walls (the joints are
// recessed), so the colour corner in the image is this point.
Eigen::Vector3d BrickCornerNear(const Chimney& chimney, const Eigen::Vector3d& look_at) {
  const auto& p = chimney.params();
  const double row_h = p.element_h_m + p.joint_m;
  const auto row = static_cast<int>(std::floor((look_at.z() - p.z_min_m) / row_h));
  const double r_course = chimney.InRadius(p.z_min_m + (row + 0.5) * row_h);
  const auto n = std::llround(2 * M_PI * r_course / (p.element_w_m + p.joint_m));
  const double angular = 2 * M_PI / static_cast<double>(n);
  const double offset = row % 2 ? angular / 2 : 0;
  double theta = std::atan2(look_at.y(), look_at.x());
  if (theta < 0) theta += 2 * M_PI;
  const double brick = std::floor((theta + offset) / angular);
  const double corner_theta = brick * angular - offset + p.joint_m / r_course;
  const double corner_z = p.z_min_m + row * row_h + p.joint_m + p.element_h_m;
  const double r = chimney.BaseRadius(corner_theta, corner_z);
  return {r * std::cos(corner_theta), r * std::sin(corner_theta), corner_z};
}

// Subpixel position along a profile where the smoothed intensity crosses halfway
// between the levels at its two ends (a step edge, whatever its blur; the ends
// are averaged so the texture's grain does not pull the level).
double EdgeCrossing(const std::vector<double>& profile, double start) {
  const std::size_t n = profile.size();
  const double mid = (profile[0] + profile[1] + profile[n - 2] + profile[n - 1]) / 4;
  for (std::size_t i = 1; i < profile.size(); ++i) {
    if ((profile[i - 1] - mid) * (profile[i] - mid) <= 0 && profile[i] != profile[i - 1]) {
      return start + (i - 1) + (mid - profile[i - 1]) / (profile[i] - profile[i - 1]);
    }
  }
  return start + profile.size() / 2.0;
}

// The corner of a brick face occupying the quadrant x > corner.x, y > corner.y
// of the image (image x runs down the wall, y along theta): each edge is located
// on several profiles that cross it, a line is fitted to each, and the lines meet.
cv::Point2d FindCorner(const cv::Mat& image, const Eigen::Vector2d& guess) {
  cv::Mat grey, smooth;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  grey.convertTo(grey, CV_64F);
  cv::GaussianBlur(grey, smooth, cv::Size(0, 0), 0.8);
  const int gx = static_cast<int>(std::lround(guess.x())),
            gy = static_cast<int>(std::lround(guess.y()));
  // Top edge: rows inside the brick, crossing in x. Leading edge: columns, crossing in y.
  std::vector<cv::Point2d> top, leading;
  for (int k = 3; k <= 12; ++k) {
    std::vector<double> row, column;
    for (int i = -3; i <= 3; ++i) {
      row.push_back(smooth.at<double>(gy + k, gx + i));
      column.push_back(smooth.at<double>(gy + i, gx + k));
    }
    top.emplace_back(EdgeCrossing(row, gx - 3), gy + k);
    leading.emplace_back(gx + k, EdgeCrossing(column, gy - 3));
  }
  // x = a + b y for the top edge, y = c + d x for the leading edge.
  auto fit = [](const std::vector<cv::Point2d>& pts, bool x_of_y) {
    double n = 0, st = 0, sv = 0, stt = 0, stv = 0;
    for (const auto& p : pts) {
      const double t = x_of_y ? p.y : p.x, v = x_of_y ? p.x : p.y;
      n += 1, st += t, sv += v, stt += t * t, stv += t * v;
    }
    const double slope = (n * stv - st * sv) / (n * stt - st * st);
    return std::pair{(sv - slope * st) / n, slope};
  };
  const auto [a, b] = fit(top, true);
  const auto [c, d] = fit(leading, false);
  const double y = (c + d * a) / (1 - d * b);
  return {a + b * y, y};
}

// Ground truth in the images: a mortar corner appears where the camera model
// projects it, and triangulating it from the stereo pair finds it again.
TEST(Simulator, MortarCornerProjectsAndTriangulatesToGroundTruth) {
  // Without the fine grain, so the edge estimate measures geometry, not texture.
  ChimneyParams params = PresetParams("industrial");
  params.grain = 0;
  const Scene scene(params, 1920, 1200);
  const double t = 0.3;
  const Eigen::Isometry3d world_from_cam0 = scene.WorldFromCam(0, t);
  const auto centre_hit = scene.chimney.Intersect(
      world_from_cam0.translation(), world_from_cam0.linear() * Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(centre_hit);
  // A corner above both cameras (see BrickCornerNear), inside both images.
  const Eigen::Vector3d corner =
      BrickCornerNear(scene.chimney, centre_hit->point + Eigen::Vector3d(0, 0, 0.25));
  std::vector<cv::Point2d> found(2);
  std::vector<Eigen::Vector3d> rays(2);
  for (int c = 0; c < 2; ++c) {
    const Eigen::Isometry3d cam_from_world = scene.WorldFromCam(c, t).inverse();
    const auto expected = scene.rig[c].camera.Project(cam_from_world * corner);
    ASSERT_TRUE(expected && scene.rig[c].camera.Contains(*expected));
    // Only the corner's surroundings, 4 x 4 rays per pixel (a pixel integrates).
    const cv::Rect around(static_cast<int>(expected->x()) - 24,
                          static_cast<int>(expected->y()) - 24, 48, 48);
    found[c] = FindCorner(scene.Render(c, t, true, around, 4), *expected);
    std::printf("cam%d: corner found %.3f px from its projection\n", c,
                std::hypot(found[c].x - expected->x(), found[c].y - expected->y()));
    EXPECT_LT(std::hypot(found[c].x - expected->x(), found[c].y - expected->y()), 0.5)
        << "cam" << c << " expected " << expected->transpose() << " found " << found[c];
    rays[c] = scene.WorldFromCam(c, t).linear() *
              scene.rig[c].camera.Unproject({found[c].x, found[c].y}).normalized();
  }
  // Midpoint of the closest points of the two rays.
  const Eigen::Vector3d o0 = scene.WorldFromCam(0, t).translation();
  const Eigen::Vector3d o1 = scene.WorldFromCam(1, t).translation();
  const Eigen::Vector3d w = o0 - o1;
  const double a = rays[0].dot(rays[0]), b = rays[0].dot(rays[1]), c = rays[1].dot(rays[1]);
  const double d = rays[0].dot(w), e = rays[1].dot(w);
  const double s0 = (b * e - c * d) / (a * c - b * b), s1 = (a * e - b * d) / (a * c - b * b);
  const Eigen::Vector3d triangulated = 0.5 * (o0 + s0 * rays[0] + o1 + s1 * rays[1]);
  EXPECT_LT((triangulated - corner).norm(), 0.002) << (triangulated - corner).transpose();
  std::printf("mortar corner: triangulated %.2f mm from ground truth\n",
              (triangulated - corner).norm() * 1000);
}

TEST(Simulator, RaysHitTheWallWhereTheCameraModelProjects) {
  const Scene scene("mockup", 480, 300);
  const Eigen::Isometry3d world_from_cam = scene.WorldFromCam(1, 1.0);
  const RayTable rays(scene.rig[1].camera);
  double worst = 0;
  for (int v = 5; v < 300; v += 37) {
    for (int u = 3; u < 480; u += 41) {
      const auto hit = scene.chimney.Intersect(
          world_from_cam.translation(), world_from_cam.linear() * rays.At(u, v).cast<double>());
      ASSERT_TRUE(hit);
      // The hit is where the ray first enters the wall: free space 1 mm before,
      // material 1 mm after (the side of a joint counts) ...
      const Eigen::Vector3d dir = world_from_cam.linear() * rays.At(u, v).cast<double>();
      auto inside = [&](const Eigen::Vector3d& q) {
        return std::hypot(q.x(), q.y()) - scene.chimney.Radius(std::atan2(q.y(), q.x()), q.z());
      };
      EXPECT_LT(inside(hit->point - 1e-3 * dir), 0);
      EXPECT_GT(inside(hit->point + 1e-3 * dir), 0);
      // ... and projects back into the pixel it was cast from.
      const auto back = scene.rig[1].camera.Project(world_from_cam.inverse() * hit->point);
      ASSERT_TRUE(back);
      worst = std::max(worst, (*back - Eigen::Vector2d(u, v)).norm());
    }
  }
  EXPECT_LT(worst, 1e-3);
}

// The ray caster's atan2 against the library's, all around and on the octants' edges.
TEST(Noise, FastAtan2MatchesTheLibrary) {
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const double angle = -M_PI + 2 * M_PI * i / 100000.0;
    for (double r : {1e-3, 1.0, 2.75, 1e4}) {
      const double x = r * std::cos(angle), y = r * std::sin(angle);
      worst = std::max(worst, std::abs(FastAtan2(y, x) - std::atan2(y, x)));
    }
  }
  for (double x : {-2.0, -1.0, 0.0, 1.0, 2.0}) {
    for (double y : {-2.0, -1.0, 0.0, 1.0, 2.0}) {
      if (x != 0 || y != 0) worst = std::max(worst, std::abs(FastAtan2(y, x) - std::atan2(y, x)));
    }
  }
  EXPECT_LT(worst, 1e-10);
  EXPECT_EQ(FastAtan2(0, 0), 0);
}

// The floors of this translation unit (the portable trick, unless the tests are built for
// SSE4.1) against the library's, on integers, halves and either side of them.
TEST(Noise, FloorsAndRoundsAreExact) {
  int differ = 0;
  for (int i = -3000; i <= 3000; ++i) {
    for (double x : {i * 0.5, i * 0.5 + 1e-9, i * 0.5 - 1e-9, i * 1234.567, i * 1e-7}) {
      differ += FastFloor(x) != std::floor(x) || FloorToInt(x) != std::floor(x) ||
                FastRound(x) != std::round(x);
    }
  }
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(FloorToInt(1e12 + 0.5), 1000000000000);
  EXPECT_EQ(FloorToInt(-1e12 - 0.5), -1000000000001);
}

// The sensor's noise on a flat field: mean, standard deviation of the shot and read noise
// model, and no correlation between neighbouring values, channels or rows.
TEST(Sensor, NoiseOnAFlatFieldHasTheModelsStatistics) {
  ImageFormation f;
  const double level_dn = 100;
  const cv::Mat flat(600, 960, CV_32FC3, cv::Scalar::all(level_dn / (255.0 * f.exposure)));
  const cv::Mat image = ToSensorImage(flat, f, 7);
  cv::Mat values;
  image.reshape(1).convertTo(values, CV_64F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(values, mean, stddev);
  const double sigma = std::sqrt(f.read_noise_dn * f.read_noise_dn + f.shot_noise_dn2 * level_dn);
  EXPECT_NEAR(mean[0], level_dn, 0.02);
  EXPECT_NEAR(stddev[0], std::hypot(sigma, 1 / std::sqrt(12.0)), 0.02 * sigma);  // + rounding
  auto correlation = [&](const cv::Mat& a, const cv::Mat& b) {
    cv::Mat da = a - mean[0], db = b - mean[0];
    return da.dot(db) / std::sqrt(da.dot(da) * db.dot(db));
  };
  const int w = values.cols;
  EXPECT_LT(std::abs(correlation(values.colRange(0, w - 3), values.colRange(3, w))), 0.01);
  EXPECT_LT(std::abs(correlation(values.colRange(0, w - 1), values.colRange(1, w))), 0.01);
  EXPECT_LT(std::abs(correlation(values.rowRange(0, 599), values.rowRange(1, 600))), 0.01);
  // Another frame's key, another noise.
  cv::Mat other;
  ToSensorImage(flat, f, 8).reshape(1).convertTo(other, CV_64F);
  EXPECT_LT(std::abs(correlation(values, other)), 0.01);
}

// A lattice table holds the values the hash gives, inside its rectangle and out of it.
TEST(Noise, LatticeTableChangesNoValue) {
  const LatticeTable table(-3, 2, 10, 7, 42);
  int differ = 0;
  for (double x = -6; x < 10; x += 0.173) {
    for (double y = -1; y < 12; y += 0.131) {
      differ += ValueNoiseOf(x, y, table) != ValueNoise(x, y, 42);
    }
  }
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(table(0, 5), UniformAt(0, 5, 42));
  EXPECT_EQ(table(100, -100), UniformAt(100, -100, 42));
}

// The octagon's tan on a panel, |x| <= pi/8 (and a little more), against the library's.
TEST(Noise, TanNearZeroMatchesTheLibraryOnAPanel) {
  double worst = 0;
  for (int i = -100000; i <= 100000; ++i) {
    const double x = (M_PI / 8 + 0.01) * i / 100000.0;
    worst = std::max(worst, std::abs(TanNearZero(x) - std::tan(x)));
  }
  EXPECT_LT(worst, 1e-14);
}

// How far a ray caster's hits lie from a reference's: the worst distance, and how many hits
// are more than 20 um apart or have another albedo (smooth albedo fields move by a float's
// last bit; a texture cell or a joint would change it by far more).
struct HitAgreement {
  int hits = 0, apart = 0, other_albedo = 0;
  double worst = 0;
  void Add(const WallHit& a, const WallHit& b) {
    ++hits;
    const double distance = (a.point - b.point).norm();
    worst = std::max(worst, distance);
    apart += distance > 20e-6;
    other_albedo += (a.albedo - b.albedo).cwiseAbs().maxCoeff() > 1e-5f;
  }
  // At most one hit in 10,000 apart or of another albedo.
  void ExpectAgreeing() const {
    EXPECT_LE(apart, hits / 10000) << apart << " of " << hits << ", worst " << worst;
    EXPECT_LE(other_albedo, hits / 10000) << other_albedo << " of " << hits;
  }
};

// The ray caster's faster searches find the hits of the plain one, one ray at a time and a
// row's in a batch (BaseExits): the octagon's exit plane against Newton's search (the same
// octagon with a vanishing ovality takes that path), and the search started from the row's
// previous rays against a fresh one. On a smooth wall the hits are the base shape's exits; on
// the wall in relief a ray that grazes the edge of a joint may find the other side of it.
TEST(Chimney, FastIntersectionsFindThePlainSearchesHits) {
  for (const char* preset : {"mockup", "industrial"}) {
    for (const bool smooth : {true, false}) {
      SCOPED_TRACE(std::string(preset) + (smooth ? ", smooth" : ", in relief"));
      ChimneyParams params = PresetParams(preset);
      if (smooth) {
        params.joint_depth_m = 0;
        params.ladder_theta_rad.reset();
        params.door_panel = -1;
      }
      const Scene scene(params, 480, 300);
      ChimneyParams nearly = scene.chimney.params();
      nearly.ovality = nearly.ovality == 0 ? 1e-15 : nearly.ovality;
      const Chimney plain_search(nearly, scene.chimney.defects());
      const RayTable rays(scene.rig[0].camera);
      HitAgreement agreement;
      int batched = 0;
      for (double t : {0.5, 3.0, 7.5}) {
        const Eigen::Isometry3d world_from_cam = scene.WorldFromCam(0, t);
        const Eigen::Vector3d origin = world_from_cam.translation();
        for (int v = 0; v < 300; v += 7) {
          RayHint hint;
          RayBatch batch;  // the row's exits together, as the renderer finds them
          batch.Resize(480);
          for (int u = 0; u < 480; ++u) {
            const Eigen::Vector3d dir = world_from_cam.linear() * rays.At(u, v).cast<double>();
            batch.dx[u] = dir.x();
            batch.dy[u] = dir.y();
            batch.dz[u] = dir.z();
          }
          scene.chimney.BaseExits(origin, &batch);
          for (int u = 0; u < 480; ++u) {
            const Eigen::Vector3d dir(batch.dx[u], batch.dy[u], batch.dz[u]);
            const auto plain = plain_search.Intersect(origin, dir);
            for (const auto& fast : {scene.chimney.Intersect(origin, dir, &hint),
                                     scene.chimney.IntersectAt(origin, dir, batch, u)}) {
              ASSERT_EQ(fast.has_value(), plain.has_value()) << u << ", " << v;
              // The relief's bisection ends within 10 um of a joint's side; a long step's
              // (a missing brick, the door, the ladder) within 1/1024 of it, which few rays meet.
              if (fast) agreement.Add(*fast, *plain);
            }
            batched += batch.range[u] > 0;
          }
        }
      }
      // Newton's searches stop within 0.04 um of the base shape.
      if (smooth) {
        EXPECT_LT(agreement.worst, 0.1e-6);
      }
      agreement.ExpectAgreeing();
      EXPECT_GT(agreement.hits, 60000);
      // Every ray that meets the wall has its exit from the batch.
      EXPECT_GE(batched, agreement.hits / 2);
    }
  }
}

// Where brickwork alone is near, the relief's steps end at the joint edge the ray crosses
// (Chimney::BrickEdgeCrossing), found from the edges' planes; elsewhere they are bisected. A
// crack whose box covers the wall but whose line lies below the section changes no sample and
// makes every step bisected: the hits agree (measured: 142,931 hits, the worst 8 um apart, no
// albedo other).
TEST(Chimney, BrickEdgesFindTheBisectionsHits) {
  const ChimneyParams params = PresetParams("industrial");
  const Scene scene(params, 480, 300);
  Defect nowhere;
  nowhere.type = DefectType::kCrack;
  nowhere.theta_min = 0;
  nowhere.theta_max = 2 * M_PI;
  nowhere.z_min = params.z_min_m;
  nowhere.z_max = params.z_max_m;
  nowhere.polyline = {{0, params.z_min_m - 10}, {1, params.z_min_m - 10}};
  const Chimney bisected(params, {nowhere});
  const RayTable rays(scene.rig[0].camera);
  HitAgreement agreement;
  for (double t : {0.5, 3.0, 7.5}) {
    const Eigen::Isometry3d world_from_cam = scene.WorldFromCam(0, t);
    const Eigen::Vector3d origin = world_from_cam.translation();
    for (int v = 0; v < 300; v += 3) {
      for (int u = 0; u < 480; ++u) {
        const Eigen::Vector3d dir = world_from_cam.linear() * rays.At(u, v).cast<double>();
        const auto edge = scene.chimney.Intersect(origin, dir);
        const auto plain = bisected.Intersect(origin, dir);
        ASSERT_EQ(edge.has_value(), plain.has_value());
        if (edge) agreement.Add(*edge, *plain);
      }
    }
  }
  EXPECT_GT(agreement.hits, 100000);
  agreement.ExpectAgreeing();
}

// The grid that finds the defects near a wall point changes no sample: the same defects
// with 60 more beyond the section (too many to index) give the same wall, near every
// defect and across the seam.
TEST(Chimney, DefectIndexChangesNoSample) {
  for (const char* preset : {"mockup", "industrial"}) {
    SCOPED_TRACE(preset);
    const ChimneyParams params = PresetParams(preset);
    std::vector<Defect> defects = GenerateDefects(params, 9, 3);
    Defect seam = defects[1];  // one across theta = 0
    seam.id = 10;
    const double half = (seam.theta_max - seam.theta_min) / 2;
    seam.theta_min = -half;
    seam.theta_max = half;
    seam.centre.x() = 0;
    defects.push_back(seam);
    std::vector<Defect> padded = defects;
    for (int i = 0; i < 60; ++i) {
      Defect far = defects[0];
      far.z_min += 100;
      far.z_max += 100;
      padded.push_back(far);
    }
    const Chimney indexed(params, defects), plain(params, padded);
    int differ = 0, samples = 0;
    for (const Defect& d : defects) {
      const double dt = d.theta_max - d.theta_min, dz = d.z_max - d.z_min;
      for (int i = -20; i <= 220; ++i) {
        for (int j = -20; j <= 220; ++j) {
          const double theta = d.theta_min + dt * i / 200.0, z = d.z_min + dz * j / 200.0;
          const WallSample a = indexed.Surface(theta, z), b = plain.Surface(theta, z);
          differ += a.depth_m != b.depth_m || a.albedo != b.albedo;
          ++samples;
        }
      }
    }
    EXPECT_EQ(differ, 0) << "of " << samples;
  }
}

TEST(Simulator, VignettingInAWhiteWallMatchesTheGroundTruthModel) {
  TempDir temp;
  SimulateOptions options;
  options.preset = "white";
  options.out_dir = temp / "white";
  options.frames = 2;
  options.width = 480;
  options.height = 300;
  options.noise = false;
  options.mesh_spacing_m = 0;
  Simulate(options);
  // The same frame without vignetting, then the ratio against the written model.
  const Scene scene("white", 480, 300);
  const cv::Mat flat = scene.Render(0, 0.0, false);
  const cv::Mat recorded = cv::imread(temp / "white/mav0/cam0/data/1700000000000000000.png");
  const cv::Mat model =
      cv::imread(temp / "white/ground_truth/vignetting_cam0.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(model.type(), CV_16UC1);
  double worst = 0;
  int compared = 0;
  for (int v = 0; v < 300; ++v) {
    for (int u = 0; u < 480; ++u) {
      const double denominator = flat.at<cv::Vec3b>(v, u)[1];
      if (denominator < 120) continue;
      const double ratio = recorded.at<cv::Vec3b>(v, u)[1] / denominator;
      worst = std::max(worst, std::abs(ratio - model.at<std::uint16_t>(v, u) / 65535.0));
      ++compared;
    }
  }
  EXPECT_GT(compared, 10000);
  EXPECT_LT(worst, 0.01);
  std::printf("vignetting: worst difference %.4f over %d pixels\n", worst, compared);
  const auto json =
      nlohmann::json::parse(io::testing::ReadFile(temp / "white/ground_truth/vignetting.json"));
  EXPECT_NEAR(json["cam0"]["k1"].get<double>(), SimulatedVignetting(scene.rig)[0].k1, 1e-15);
}

SimulateOptions Tiny(const std::string& out) {
  SimulateOptions options;
  options.preset = "industrial";
  options.out_dir = out;
  options.frames = 4;
  options.width = 160;
  options.height = 100;
  options.mesh_spacing_m = 0.1;
  return options;
}

TEST(Simulator, SameSeedGivesIdenticalFiles) {
  TempDir temp;
  Simulate(Tiny(temp / "a"));
  Simulate(Tiny(temp / "b"));
  SimulateOptions other = Tiny(temp / "c");
  other.seed = 2;
  Simulate(other);
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(temp.path() / "a")) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), temp.path() / "a");
    EXPECT_EQ(io::testing::ReadFile(entry.path()), io::testing::ReadFile(temp.path() / "b" / rel))
        << rel;
    ++files;
  }
  EXPECT_GT(files, 15u);
  const std::string image = "mav0/cam0/data/1700000000000000000.png";
  EXPECT_NE(io::testing::ReadFile(temp / ("a/" + image)),
            io::testing::ReadFile(temp / ("c/" + image)));
}

TEST(Simulator, OutputPassesFlueCheckAndHoldsGroundTruth) {
  TempDir temp;
  const SimulateSummary summary = Simulate(Tiny(temp / "f"));
  io::FlightCheckOptions check;
  check.dataset.root = temp / "f";
  const io::FlightReport report = CheckFlight(check);
  EXPECT_TRUE(report.Clean()) << (report.problems.items().empty()
                                      ? ""
                                      : report.problems.items()[0].ToString());
  EXPECT_EQ(report.poses_file, "poses.csv");
  EXPECT_EQ(report.stereo_pairs, 4u);
  EXPECT_NEAR(report.baseline_m, 0.2, 1e-12);

  const auto defects =
      nlohmann::json::parse(io::testing::ReadFile(temp / "f/ground_truth/defects.json"));
  ASSERT_EQ(defects["defects"].size(), 9u);
  const Chimney chimney(PresetParams("industrial"), {});
  for (const auto& d : defects["defects"]) {
    const double theta = d["theta_deg"].get<double>() * M_PI / 180, z = d["v_m"].get<double>();
    EXPECT_NEAR(d["u_m"].get<double>(), theta * chimney.MeanRadius(z), 1e-9);
    const Eigen::Vector3d p(d["position_m"][0], d["position_m"][1], d["position_m"][2]);
    EXPECT_NEAR(std::atan2(p.y(), p.x()), std::remainder(theta, 2 * M_PI), 1e-9);
    EXPECT_NEAR(std::hypot(p.x(), p.y()), chimney.BaseRadius(theta, z), 0.06);  // within its depth
  }
  EXPECT_GT(summary.mesh_faces, 1000u);
}

TEST(Simulator, OnboardEstimateHasTheStatedYawMisregistration) {
  TempDir temp;
  SimulateOptions options = Tiny(temp / "f");
  options.frames = 60;
  Simulate(options);
  const io::Trajectory truth = io::ReadPoseFile(temp / "f/ground_truth/trajectory.csv");
  const io::Trajectory onboard = io::ReadPoseFile(temp / "f/poses.csv");
  ASSERT_EQ(truth.size(), onboard.size());
  const auto summary = nlohmann::json::parse(io::testing::ReadFile(temp / "f/summary.json"));
  const double yaw = summary["yaw_misregistration_deg"].get<double>();
  EXPECT_LE(std::abs(yaw), 10.0);
  double mean_yaw_error = 0, max_position_error = 0;
  const Eigen::AngleAxisd undo(-yaw * M_PI / 180, Eigen::Vector3d::UnitZ());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto& a = truth.poses()[i].world_from_body;
    const auto& b = onboard.poses()[i].world_from_body;
    const Eigen::Matrix3d d = a.linear().transpose() * b.linear();
    mean_yaw_error += std::atan2(d(1, 0), d(0, 0)) * 180 / M_PI / truth.size();
    max_position_error =
        std::max(max_position_error, (undo * b.translation() - a.translation()).norm());
  }
  EXPECT_NEAR(mean_yaw_error, yaw, 0.5);
  EXPECT_GT(max_position_error, 0.005);  // the estimate is not the truth ...
  EXPECT_LT(max_position_error, 0.2);    // ... but a usable prior
}

TEST(Simulator, BadOptionsAreRefused) {
  TempDir temp;
  SimulateOptions options = Tiny(temp / "f");
  options.preset = "cathedral";
  try {
    Simulate(options);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("presets: mockup, industrial, white"), std::string::npos);
  }
  options = Tiny(temp / "f");
  options.standoff_m = 3.0;
  EXPECT_THROW(Simulate(options), InputError);
  options = Tiny("");
  EXPECT_THROW(Simulate(options), InputError);
}

}  // namespace
}  // namespace flue::sim
