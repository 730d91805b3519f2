// `flue tags` (pipeline/tags_job.h) on simulated flights with the down camera, against
// ground_truth/tags.json and ground_truth/trajectory.csv.
//
// Alignment: a rigid transform (Umeyama, no scale) of all mapped tag corners onto their
// true positions; the camera poses are moved by the same transform (never fitted to the
// trajectory). Printed beside it: the alignment by the origin tag alone (its true pose
// and the map's definition, map_from_origin = diag(1, -1, -1)), where the origin tag's
// own small tilt error grows with the distance from it. Metrics: corner error = distance
// of each mapped corner from its true position, mm; camera error = distance of each
// posed frame's body position from the true one, mm.

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/pose_file.h"
#include "pipeline/tags_job.h"
#include "simulation/simulator.h"
#include "tests/support/flight_fixture.h"

namespace flue::pipeline {
namespace {

using io::testing::TempDir;

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

Eigen::Isometry3d PoseOf(const nlohmann::json& j) {
  const auto& p = j["position_m"];
  const auto& q = j["orientation_wxyz"];
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                                     q[3].get<double>())
                      .normalized()
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  return pose;
}

struct Accuracy {
  int tags = 0, frames = 0, posed = 0;
  double corner_max_mm = 0, corner_rms_mm = 0, camera_rms_mm = 0, camera_max_mm = 0;
  double origin_aligned_corner_max_mm = 0;
  std::vector<double> lost_heights_m, posed_heights_m;
  TagsSummary summary;
};

Accuracy RunFlight(const TempDir& temp, std::uint64_t seed, double tag_size_m, double speed_mps,
                   int frames, int origin = -1, const std::string& preset = "mockup") {
  sim::SimulateOptions s;
  s.preset = preset;
  s.out_dir = temp / "flight";
  s.seed = seed;
  s.frames = frames;
  s.width = 160;  // the stereo pair is not used here
  s.height = 100;
  s.mesh_spacing_m = 0;
  s.defects = 0;
  s.speed_mps = speed_mps;
  s.down_camera = true;
  s.tag_size_m = tag_size_m;
  sim::Simulate(s);
  TagsOptions o;
  o.flight_dir = s.out_dir;
  o.out_dir = temp / "tags";
  o.map.tag_size_m = tag_size_m;
  o.map.origin_tag = origin;
  Accuracy a;
  a.summary = RunTags(o);

  std::map<int, nlohmann::json> truth;
  const nlohmann::json truth_file = ReadJson(temp / "flight/ground_truth/tags.json");
  for (const auto& t : truth_file["tags"]) truth[t["id"].get<int>()] = t;
  const nlohmann::json map = ReadJson(temp / "tags/tags.json");
  const int origin_id = map["origin_tag"];
  Eigen::Isometry3d map_from_origin = Eigen::Isometry3d::Identity();
  map_from_origin.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Isometry3d world_from_map_by_origin =
      PoseOf(truth.at(origin_id)) * map_from_origin.inverse();
  std::vector<Eigen::Vector3d> mapped, real;
  for (const auto& t : map["tags"]) {
    ++a.tags;
    const auto& true_corners = truth.at(t["id"].get<int>())["corners_m"];
    for (int k = 0; k < 4; ++k) {
      const auto& c = t["corners_m"][k];
      const auto& g = true_corners[k];
      mapped.emplace_back(c[0].get<double>(), c[1].get<double>(), c[2].get<double>());
      real.emplace_back(g[0].get<double>(), g[1].get<double>(), g[2].get<double>());
      a.origin_aligned_corner_max_mm =
          std::max(a.origin_aligned_corner_max_mm,
                   1000 * (world_from_map_by_origin * mapped.back() - real.back()).norm());
    }
  }
  Eigen::Matrix3Xd src(3, mapped.size()), dst(3, real.size());
  for (std::size_t i = 0; i < mapped.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) = mapped[i];
    dst.col(static_cast<Eigen::Index>(i)) = real[i];
  }
  const Eigen::Isometry3d world_from_map(Eigen::umeyama(src, dst, false));
  double corner2 = 0;
  for (std::size_t i = 0; i < mapped.size(); ++i) {
    const double e = 1000 * (world_from_map * mapped[i] - real[i]).norm();
    a.corner_max_mm = std::max(a.corner_max_mm, e);
    corner2 += e * e;
  }
  for (std::size_t i = 0; i < mapped.size(); i += 4) {
    double e = 0;
    for (std::size_t k = i; k < i + 4; ++k)
      e = std::max(e, 1000 * (world_from_map * mapped[k] - real[k]).norm());
    std::cout << "  tag " << map["tags"][i / 4]["id"] << " in " << map["tags"][i / 4]["frames"]
              << " frames: " << e << " mm\n";
  }
  a.corner_rms_mm = std::sqrt(corner2 / static_cast<double>(mapped.size()));
  const io::Trajectory body = io::ReadPoseFile(temp / "flight/ground_truth/trajectory.csv");
  const io::Trajectory posed = io::ReadPoseFile(temp / "tags/camera_poses.csv");
  double sum2 = 0;
  for (const io::StampedPose& p : posed.poses()) {
    const io::PoseSample t = body.At(p.t_ns, 20'000'000);
    EXPECT_EQ(t.status, io::PoseLookup::kOk);
    const double e = 1000 * ((world_from_map * p.world_from_body).translation() -
                             t.world_from_body.translation())
                                .norm();
    sum2 += e * e;
    a.camera_max_mm = std::max(a.camera_max_mm, e);
    a.posed_heights_m.push_back(t.world_from_body.translation().z());
  }
  a.posed = static_cast<int>(posed.size());
  a.camera_rms_mm = posed.empty() ? 0 : std::sqrt(sum2 / static_cast<double>(posed.size()));
  const nlohmann::json summary = ReadJson(temp / "tags/summary.json");
  a.frames = summary["frames"];
  for (std::size_t i = 0; i < a.posed_heights_m.size(); i += 6) {
    std::cout << "  posed at " << a.posed_heights_m[i] << " m\n";
  }
  for (const auto& t : summary["frames_without_pose_ns"]) {
    a.lost_heights_m.push_back(
        body.At(t.get<std::int64_t>(), 20'000'000).world_from_body.translation().z());
  }
  std::cout << preset << ", seed " << seed << ", tags " << tag_size_m << " m, speed " << speed_mps
            << " m/s: " << a.tags << " tags mapped, corner error rms " << a.corner_rms_mm
            << " mm, max " << a.corner_max_mm << " mm (aligned by the origin tag alone: max "
            << a.origin_aligned_corner_max_mm << " mm); " << a.posed << " of " << a.frames
            << " frames posed, camera error rms " << a.camera_rms_mm << " mm, max "
            << a.camera_max_mm << " mm; BA " << a.summary.map.initial_rms_px << " -> "
            << a.summary.map.final_rms_px << " px, " << a.summary.map.keyframes << " keyframes ("
            << a.summary.map.solver_report << ")\n";
  return a;
}

TEST(TagMap, CornersWithin2mmAndCamerasWithin1cm) {
  for (const auto& [seed, size, speed] :
       {std::tuple{1ULL, 0.16, 0.0}, std::tuple{2ULL, 0.12, 1.0}}) {
    TempDir temp;
    const Accuracy a = RunFlight(temp, seed, size, speed, 24);
    EXPECT_GE(a.tags, 6);
    EXPECT_LE(a.corner_max_mm, 2.0);
    EXPECT_EQ(a.posed, a.frames);  // low over the floor: every frame sees tags
    EXPECT_LE(a.camera_rms_mm, 10.0);
    EXPECT_LE(a.camera_max_mm, 10.0);
    // One covariance row per pose: t_ns and 36 entries, positive definite, its position
    // sigma of the order of the errors seen (sub-cm here).
    std::ifstream cov(temp / "tags/camera_poses_cov.csv");
    std::string line;
    std::getline(cov, line);
    int rows = 0;
    while (std::getline(cov, line)) {
      std::vector<double> v;
      std::stringstream ss(line);
      for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
      ASSERT_EQ(v.size(), 37u);
      Eigen::Matrix<double, 6, 6> c;
      for (int i = 0; i < 36; ++i) c(i / 6, i % 6) = v[1 + i];
      using Solver = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>;
      EXPECT_GT(Solver(c).eigenvalues().minCoeff(), 0);
      const double sigma_mm = 1000 * std::sqrt(c(0, 0) + c(1, 1) + c(2, 2));
      EXPECT_GT(sigma_mm, 0.01);
      EXPECT_LT(sigma_mm, 10.0);
      ++rows;
    }
    EXPECT_EQ(rows, a.posed);
  }
}

TEST(TagMap, IndustrialFloorFromAWiderHelix) {
  TempDir temp;
  // 5.5 m across, 45 panels, the helix 1.25 m from the axis climbing from 1 m to 2.3 m.
  const Accuracy a = RunFlight(temp, 5, 0.16, 1.5, 60, -1, "industrial");
  EXPECT_GE(a.tags, 20);
  EXPECT_LE(a.corner_max_mm, 2.0);
  EXPECT_EQ(a.posed, a.frames);
  EXPECT_LE(a.camera_rms_mm, 10.0);
}

TEST(TagMap, TagsAreLostHighUp) {
  TempDir temp;
  // Small tags and a fast climb: their edges shrink under the detector's reach.
  const Accuracy a = RunFlight(temp, 3, 0.06, 1.5, 40);
  ASSERT_FALSE(a.lost_heights_m.empty());
  ASSERT_GT(a.posed, 0);
  const double lowest_lost = *std::min_element(a.lost_heights_m.begin(), a.lost_heights_m.end());
  const double highest_posed =
      *std::max_element(a.posed_heights_m.begin(), a.posed_heights_m.end());
  std::cout << a.lost_heights_m.size() << " frames lost, the lowest at " << lowest_lost
            << " m; posed up to " << highest_posed << " m\n";
  EXPECT_GT(lowest_lost, 1.5);
  EXPECT_EQ(a.posed + static_cast<int>(a.lost_heights_m.size()), a.frames);
}

TEST(TagMap, ClearErrors) {
  TempDir temp;
  io::testing::CopyTinyFlight(temp.path() / "tiny");
  TagsOptions o;
  o.flight_dir = temp / "tiny";
  o.out_dir = temp / "out";
  try {
    RunTags(o);
    ADD_FAILURE() << "a flight without cam2 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("has no cam2"), std::string::npos) << e.what();
  }
  o.camera = "cam0";
  try {
    RunTags(o);
    ADD_FAILURE() << "a flight without tags was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no tag36h11 tag detected in any of the"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("frames of mav0/cam0"), std::string::npos) << e.what();
  }
}

TEST(TagMap, UnknownOriginTagIsRefused) {
  TempDir temp;
  try {
    RunFlight(temp, 4, 0.16, 0.0, 3, 400);
    ADD_FAILURE() << "an origin tag never seen was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("origin tag 400 is never detected; tags seen: "),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace flue::pipeline
