// The dense job with the real `colmap` binary on a simulated mock-up flight,
// through point_triangulator and image_undistorter, then flue's CPU stereo
// path and COLMAP's Poisson mesher; resuming after a kill; clear errors.

#include "pipeline/dense_job.h"

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>

#include "io/colmap_model.h"
#include "io/dataset.h"
#include "io/error.h"
#include "io/mesh.h"
#include "io/pose_file.h"
#include "io/project_db.h"
#include "io/subprocess.h"
#include "io/text_lines.h"
#include "pipeline/fast_job.h"
#include "pipeline/wall_orthoimage.h"
#include "reconstruction/trajectory_error.h"
#include "simulation/chimney.h"
#include "tests/support/defect_contrast.h"
#include "tests/support/flight_fixture.h"
#include "tests/support/wall_truth.h"

namespace flue::pipeline {
namespace {

namespace fs = std::filesystem;
using io::testing::SimulatedFlight;
using io::testing::SimulateMockup;
using io::testing::TempDir;

nlohmann::json ReadJson(const std::string& path) {
  return nlohmann::json::parse(io::ReadTextFile(path));
}

// A stand-in COLMAP: prints the banner of a build without CUDA and runs `body`
// for every other command.
std::string FakeColmap(const TempDir& dir, const std::string& body) {
  const std::string path = dir / "fake_colmap";
  io::testing::WriteFile(path,
                         "#!/bin/sh\nif [ \"$1\" = -h ]; then\n  echo 'COLMAP 3.8 -- "
                         "Structure-from-Motion (Commit Unknown on Unknown without CUDA)'\n"
                         "  exit 0\nfi\n" +
                             body + "\n");
  fs::permissions(path, fs::perms::owner_all);
  return path;
}

// The message of the error of type E that `run` throws; a test failure if it throws none.
template <typename E>
std::string MessageOf(const std::function<void()>& run) {
  try {
    run();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return {};
}

// Four stereo pairs round a 2 m circle, cam1 0.1 m along cam0's x, both
// looking out at the wall; COLMAP's camera ids 1 and 2.
constexpr double kBaselineM = 0.1;
io::ColmapModel KnownPairs() {
  io::ColmapModel m;
  m.cameras = {io::Camera(640, 400, {500, 500, 320, 200}),
               io::Camera(640, 400, {510, 505, 320, 200})};
  m.camera_ids = {1, 2};
  for (int i = 0; i < 4; ++i) {
    const double a = i * M_PI / 2;
    Eigen::Matrix3d world_from_cam;  // z out to the wall, y down the chimney
    world_from_cam.col(2) = Eigen::Vector3d(std::cos(a), std::sin(a), 0);
    world_from_cam.col(1) = Eigen::Vector3d(0, 0, -1);
    world_from_cam.col(0) = world_from_cam.col(1).cross(world_from_cam.col(2));
    const Eigen::Vector3d centre(0.3 * std::cos(a), 0.3 * std::sin(a), 1.0 + 0.2 * i);
    for (int c = 0; c < 2; ++c) {
      io::ColmapImage image;
      image.name = "cam" + std::to_string(c) + "/" + std::to_string(i) + ".png";
      image.camera = c;
      Eigen::Isometry3d world_from_image = Eigen::Isometry3d::Identity();
      world_from_image.linear() = world_from_cam;
      world_from_image.translation() = centre + c * kBaselineM * world_from_cam.col(0);
      image.cam_from_world = world_from_image.inverse();
      m.images.push_back(image);
    }
  }
  return m;
}

// `known` as bundle_adjuster might leave it: focal lengths times `focal`, the
// scene shrunk so that the calibrated baseline is `scale` times COLMAP's.
io::ColmapModel Refined(const io::ColmapModel& known, double focal, double scale) {
  io::ColmapModel m = known;
  for (io::Camera& c : m.cameras) {
    io::PinholeIntrinsics k = c.intrinsics();
    k.fx *= focal;
    k.fy *= focal;
    c = io::Camera(c.width(), c.height(), k);
  }
  for (io::ColmapImage& image : m.images) {
    Eigen::Isometry3d world_from_image = image.cam_from_world.inverse();
    world_from_image.translation() /= scale;
    image.cam_from_world = world_from_image.inverse();
  }
  return m;
}

// Known answers: an unmoved refinement and one within the 5 % bounds must be
// used; the drift measured on the mock-up (focal +19 %, scale 1.15), either
// half of it alone, must not.
TEST(RefinementCheck, AcceptsWhatStayedAndRefusesWhatDrifted) {
  const io::ColmapModel known = KnownPairs();
  const DenseJobOptions o;
  const RefinementCheck same = CheckRefinement(known, known, known, kBaselineM, o);
  EXPECT_TRUE(same.accepted);
  EXPECT_TRUE(same.reasons.empty());
  EXPECT_NEAR(same.max_focal_change, 0, 1e-12);
  EXPECT_NEAR(same.baseline_scale, 1, 1e-9);
  const RefinementCheck close =
      CheckRefinement(known, known, Refined(known, 1.03, 0.97), kBaselineM, o);
  EXPECT_TRUE(close.accepted);
  EXPECT_NEAR(close.max_focal_change, 0.03, 1e-9);
  EXPECT_NEAR(close.baseline_scale, 0.97, 1e-9);

  const RefinementCheck drifted =
      CheckRefinement(known, known, Refined(known, 1.19, 1.15), kBaselineM, o);
  EXPECT_FALSE(drifted.accepted);
  EXPECT_EQ(drifted.reasons.size(), 2u);
  EXPECT_NEAR(drifted.max_focal_change, 0.19, 1e-9);
  EXPECT_NEAR(drifted.baseline_scale, 1.15, 1e-9);
  const RefinementCheck focal =
      CheckRefinement(known, known, Refined(known, 0.81, 1), kBaselineM, o);
  EXPECT_FALSE(focal.accepted);
  ASSERT_EQ(focal.reasons.size(), 1u);
  EXPECT_NE(focal.reasons[0].find("focal length moved by 19"), std::string::npos)
      << focal.reasons[0];
  const RefinementCheck scale =
      CheckRefinement(known, known, Refined(known, 1, 1.15), kBaselineM, o);
  EXPECT_FALSE(scale.accepted);
  ASSERT_EQ(scale.reasons.size(), 1u);
  EXPECT_NE(scale.reasons[0].find("stereo baseline"), std::string::npos) << scale.reasons[0];

  // A refined model without COLMAP ids is still compared camera by camera.
  io::ColmapModel no_ids = Refined(known, 1.19, 1);
  no_ids.camera_ids.clear();
  EXPECT_FALSE(CheckRefinement(known, known, no_ids, kBaselineM, o).accepted);
  // Nothing registered: no baseline to check, refused.
  io::ColmapModel empty = known;
  empty.images.clear();
  EXPECT_FALSE(CheckRefinement(known, known, empty, kBaselineM, o).accepted);
}

// flue fast's map as the dense workspace's sparse model: a point's track is
// the exported images that see it from its side; a map of another flight (or
// in another frame) is refused.
TEST(FastModel, TracksAreTheImagesThatSeeThePointFromItsSide) {
  const io::ColmapModel exported = KnownPairs();
  io::ColmapModel fast = exported;  // the map's own keyframes: the same four pairs
  for (io::ColmapImage& image : fast.images) image.name = "mav0/" + image.name;
  // A wall point 1.7 m in front of pair 0 (looking along +x), seen by its two images.
  io::ColmapPoint p;
  p.position = Eigen::Vector3d(2.0, 0.05, 1.05);
  p.track = {{0, 0}, {1, 0}};
  fast.points.push_back(p);
  // The same spot as the map saw it from beyond (a keyframe at x = 4 m looking
  // back): the exported cameras are on its other side, so none is given it.
  io::ColmapImage beyond = fast.images[0];
  beyond.name = "mav0/cam0/beyond.png";
  Eigen::Isometry3d world_from_beyond = Eigen::Isometry3d::Identity();
  world_from_beyond.translation() = Eigen::Vector3d(4.0, 0.0, 1.0);
  beyond.cam_from_world = world_from_beyond.inverse();
  fast.images.push_back(beyond);
  io::ColmapPoint back = p;
  back.track = {{static_cast<int>(fast.images.size() - 1), 0}};
  fast.points.push_back(back);
  const io::ColmapModel m = ModelFromFastMap(exported, fast, 3.0);
  ASSERT_EQ(m.points.size(), 1u);
  ASSERT_EQ(m.points[0].track.size(), 2u);
  EXPECT_EQ(m.points[0].track[0].image, 0);
  EXPECT_EQ(m.points[0].track[1].image, 1);
  for (const io::ColmapPoint::Element& e : m.points[0].track) {
    const io::ColmapImage& image = m.images[static_cast<std::size_t>(e.image)];
    const Eigen::Vector2d expected = *m.cameras[static_cast<std::size_t>(image.camera)].Project(
        image.cam_from_world * p.position);
    EXPECT_LT((image.keypoints[static_cast<std::size_t>(e.keypoint)].pixel - expected).norm(),
              1e-9);
    EXPECT_EQ(image.keypoints[static_cast<std::size_t>(e.keypoint)].point, 0);
  }
  // Nearer than the limit only.
  EXPECT_THROW(ModelFromFastMap(exported, fast, 1.0), InputError);
  // The map's cameras 10 cm from the export's: another frame.
  io::ColmapModel moved = fast;
  for (io::ColmapImage& image : moved.images) {
    Eigen::Isometry3d world_from_image = image.cam_from_world.inverse();
    world_from_image.translation().x() += 0.1;
    image.cam_from_world = world_from_image.inverse();
  }
  const std::string message =
      MessageOf<InputError>([&] { ModelFromFastMap(exported, moved, 3.0); });
  EXPECT_NE(message.find("not this flight's map"), std::string::npos) << message;
}

// The mock-up mesh (in the simulator's frame) unwrapped at 2 mm/px on the true
// axis into `wall_dir`: each carved-out defect it covers (a missing brick, a
// spall) stands out at 3 sigma of its ring in the deviation layer; every
// defect's contrast is printed, cracks included.
void ExpectCarvedOutDefectsStandOut(const io::Mesh& mesh, const std::string& wall_dir,
                                    const std::string& flight_root) {
  WallOrthoimageOptions wall;
  wall.mm_per_px = 2;
  wall.deep_zoom = false;
  wall.axis = io::testing::TrueAxis(sim::Chimney(sim::PresetParams("mockup"), {}).MeanRadius(2.0));
  RenderWallOrthoimage(mesh, wall_dir, wall);
  for (const io::testing::DefectContrast& d :
       io::testing::DefectContrasts(wall_dir, flight_root + "/ground_truth/defects.json")) {
    std::printf(
        "  defect %d (%s, %.1f mm deep, %.1f mm wide): %.0f %% covered (ring %.0f %%), %+.2f mm "
        "against sigma %.2f mm = %.1f sigma\n",
        d.id, d.type.c_str(), d.depth_mm, d.width_mm, 100 * d.covered, 100 * d.ring_covered,
        d.signal_mm, d.sigma_mm, d.Sigmas());
    if (d.type != "crack" && d.Measurable()) {
      EXPECT_GE(d.signal_mm, 3 * d.sigma_mm) << "defect " << d.id;
    }
  }
}

std::vector<std::string> Ran(const DenseJobSummary& s) {
  std::vector<std::string> out;
  for (const DenseStageRecord& r : s.stages)
    if (r.ran) out.push_back(r.name);
  return out;
}

TEST(DenseJob, ColmapWithKnownPosesThenCpuStereoMeetsTheMockupTruth) {
  ASSERT_FALSE(io::FindProgram("colmap").empty())
      << "colmap is not installed (./scripts/setup.sh installs it)";
  TempDir dir;
  // The known poses are the true ones: this measures the dense path itself.
  // Half the cameras' resolution: at 640x400 the fused points' error was
  // 8 mm (0.15 px of disparity), too much for 5 mm.
  const SimulatedFlight sim =
      SimulateMockup(dir / "flight", 960, 600, 0, dir / "flight/ground_truth/trajectory.csv");
  DenseJobOptions o;                 // every 4th pair to COLMAP, every pair to the CPU path
  o.mesher = DenseMesher::kPoisson;  // COLMAP's whole CPU chain
  o.poisson_depth = 9;               // 8 mm cells over the 4.4 m mock-up
  const std::string ws = dir / "ws";
  const DenseJobSummary s = RunDenseJob(sim.flight, ws, o);
  EXPECT_FALSE(s.cuda);  // Debian's COLMAP
  EXPECT_EQ(s.backend, "cpu");
  ASSERT_EQ(Ran(s), DenseStageNames(true, false, DenseMesher::kPoisson));
  for (const DenseStageRecord& r : s.stages)
    std::printf("  %s: %.1f s\n", r.name.c_str(), r.seconds);

  const nlohmann::json summary = ReadJson(ws + "/summary.json");
  std::printf("%s\n", summary.dump(1).substr(0, 1500).c_str());
  EXPECT_EQ(summary["images"]["registered"], summary["images"]["exported"]);
  EXPECT_GT(summary["points3D"].get<int>(), 100);
  // COLMAP's refined trajectory against the known one (scale from the
  // baseline) is in the summary. With this few SIFT points bundle_adjuster
  // drifts (measured: focal lengths +19 %, scale 1.15, ATE 8.9 cm); the check
  // must then keep it away from the dense stages, which start from the known
  // poses instead.
  // The decision is checked against known answers (RefinementCheck.*); here
  // the job must act on it.
  const bool drifted = !summary["refinement_check"]["accepted"].get<bool>();
  EXPECT_EQ(summary["dense_input_model"], drifted ? "sparse/triangulated" : "sparse/refined");
  const io::ColmapModel undistorted = io::ReadColmapModel(ws + "/dense/sparse");
  EXPECT_EQ(undistorted.images.size(), summary["images"]["exported"].get<std::size_t>());
  if (drifted) {  // the undistorted images carry the calibration and the known poses
    const io::ColmapModel known = io::ReadColmapText(ws + "/sparse/known");
    for (const io::ColmapImage& image : undistorted.images) {
      if (image.name != known.images[0].name) continue;
      EXPECT_LT((image.cam_from_world.translation() - known.images[0].cam_from_world.translation())
                    .norm(),
                1e-4);
    }
  }

  const io::Mesh mesh = io::ReadPly(ws + "/dense/meshed-poisson.ply");
  std::vector<Eigen::Isometry3d> cams;
  const Eigen::Isometry3d body_from_cam0 =
      sim.flight.cameras[0].calibration.cam_from_body.inverse();
  for (std::size_t p = 0; p < sim.flight.stereo_pairs.size(); ++p)
    cams.push_back(
        sim.flight.BodyPoseAtFrame(0, sim.flight.stereo_pairs[p].frame0).world_from_body *
        body_from_cam0);
  const io::testing::WallAccuracy a =
      io::testing::MockupWallAccuracy(mesh, Eigen::Isometry3d::Identity(), *sim.flight.Rig(), cams);
  std::printf(
      "dense mesh: %zu vertices, %zu faces; mean distance to the true wall %.2f mm; "
      "completeness %.1f %% of %zu seen samples (%.1f %% within 3 cm of a vertex)\n",
      mesh.vertices.size(), mesh.faces.size(), a.mean_mm, 100 * a.completeness, a.seen,
      100 * a.completeness_at_vertices);
  // The issue asks for <= 5 mm and >= 95 % within 3 cm of the mesh (measured
  // 3.1 mm, 97.0 %; it was 3.0 mm and 96.1 % within 3 cm of a vertex before
  // the stereo changes that came with the fast map's grown rectification, when
  // only vertices counted). Most of
  // what is missing is the mock-up's door, whose only texture is a 2 mm grain,
  // finer than these 2.6 mm pixels: it comes out at the wall's level, 3 cm in
  // front of it. The rest are the strips where the helix starts and ends, seen
  // by one stereo pair only, which no neighbour can confirm.
  EXPECT_LE(a.mean_mm, 5.0);
  EXPECT_GE(a.completeness, 0.95);

  // Issue 6 on the dense mesh: its carved-out bricks and spalls stand out in
  // the deviation layer (unwrapped on the true axis, defects.json's grid;
  // measured 4.2-26 sigma). Its cracks (2-10 mm wide, 3-6 mm deep) do not yet
  // (measured 0.2-0.5 sigma): the Poisson mesh's 8 mm cells smooth them away.
  ExpectCarvedOutDefectsStandOut(mesh, dir / "wall", sim.root);

  // A rerun finds everything done; --from reruns that stage and what follows.
  EXPECT_TRUE(Ran(RunDenseJob(sim.flight, ws, o)).empty());
  o.from = "poisson_mesher";
  EXPECT_EQ(Ran(RunDenseJob(sim.flight, ws, o)),
            (std::vector<std::string>{"poisson_mesher", "import"}));
}

TEST(DenseJob, AKilledRunResumesAtTheStageItWasIn) {
  TempDir dir;
  const SimulatedFlight sim = SimulateMockup(dir / "flight", 320, 200, 24);
  const std::string ws = dir / "ws";
  // `flue dense` as a user runs it, killed (SIGTERM to its process group)
  // while COLMAP's feature_extractor runs.
  io::ProcessOptions p;
  const std::string project = dir / "project.db";
  p.argv = {FLUE_BINARY, "dense", sim.root, "--out", ws, "--every", "1", "--project", project};
  p.log_path = dir / "flue.log";
  p.grace_s = 0;
  EXPECT_THROW(
      io::RunProcess(p, {}, [&] { return !fs::exists(ws + "/logs/feature_extractor.log"); }),
      Cancelled);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const nlohmann::json before = ReadJson(ws + "/flue_dense.json");
  ASSERT_TRUE(before["completed"].contains("export"));
  ASSERT_FALSE(before["completed"].contains("feature_extractor"));

  {
    // The killed job's process is gone: the project database says so.
    const io::ProjectDatabase db(project);
    ASSERT_EQ(db.Jobs().size(), 1u);
    EXPECT_EQ(db.Jobs()[0].status, "interrupted");
    const std::vector<io::StageRecord> stages = db.Stages(db.Jobs()[0].id);
    ASSERT_EQ(stages.size(), 2u);
    EXPECT_EQ(stages[0].status, "done");
    EXPECT_EQ(stages[1].name, "feature_extractor");
    EXPECT_EQ(stages[1].status, "interrupted");
  }

  DenseJobOptions o;
  o.every_nth = 1;
  o.until = "matcher";
  o.project_db = project;
  const DenseJobSummary s = RunDenseJob(sim.flight, ws, o);
  EXPECT_EQ(Ran(s), (std::vector<std::string>{"feature_extractor", "matcher"}));
  const io::ProjectDatabase db(project);
  ASSERT_EQ(db.Jobs().size(), 2u);
  EXPECT_EQ(db.Jobs()[0].status, "done");
  const std::vector<io::StageRecord> stages = db.Stages(db.Jobs()[0].id);
  ASSERT_EQ(stages.size(), 3u);
  EXPECT_EQ(stages[0].status, "kept");
  EXPECT_EQ(stages[1].status, "done");
  EXPECT_EQ(stages[1].log, ws + "/logs/feature_extractor.log");
  const nlohmann::json after = ReadJson(ws + "/flue_dense.json");
  EXPECT_EQ(after["completed"]["export"], before["completed"]["export"]);  // not redone
  EXPECT_TRUE(after["completed"].contains("matcher"));
  EXPECT_FALSE(after["completed"].contains("point_triangulator"));  // --until
}

TEST(DenseJob, FailuresNameTheStageAndItsLog) {
  TempDir dir;
  const SimulatedFlight sim = SimulateMockup(dir / "flight", 320, 200, 8);
  DenseJobOptions o;
  o.every_nth = 1;
  const std::string ws = dir / "ws";
  const auto run = [&](const io::Dataset& flight) {
    return [&, f = &flight] { RunDenseJob(*f, ws, o); };
  };

  o.colmap = dir / "no_such_colmap";
  std::string m = MessageOf<InputError>(run(sim.flight));
  EXPECT_NE(m.find("program not found"), std::string::npos) << m;
  EXPECT_NE(m.find("--colmap"), std::string::npos) << m;

  o.colmap = FakeColmap(dir, "echo 'Processed file [1/8]'\necho 'out of memory' >&2\nexit 3");
  o.project_db = dir / "project.db";
  m = MessageOf<Error>(run(sim.flight));
  EXPECT_NE(m.find("dense stage feature_extractor"), std::string::npos) << m;
  EXPECT_NE(m.find("exited with code 3"), std::string::npos) << m;
  EXPECT_NE(m.find("out of memory"), std::string::npos) << m;
  EXPECT_NE(m.find(ws + "/logs/feature_extractor.log"), std::string::npos) << m;
  {
    const io::ProjectDatabase db(o.project_db);
    const io::JobRecord job = db.Jobs().at(0);
    EXPECT_EQ(job.status, "failed");
    EXPECT_NE(job.message.find("dense stage feature_extractor"), std::string::npos);
    const std::vector<io::StageRecord> stages = db.Stages(job.id);
    ASSERT_EQ(stages.size(), 2u);
    EXPECT_EQ(stages[1].status, "failed");
  }
  // What the earlier stage made is kept.
  EXPECT_TRUE(ReadJson(ws + "/flue_dense.json")["completed"].contains("export"));
  EXPECT_EQ(io::ReadColmapText(ws + "/sparse/export").images.size(), 16u);

  // Exit code 0 but no database: an empty output is a failure too.
  o.colmap = FakeColmap(dir, "exit 0");
  m = MessageOf<Error>(run(sim.flight));
  EXPECT_NE(m.find("dense stage feature_extractor"), std::string::npos) << m;
  EXPECT_NE(m.find("database"), std::string::npos) << m;

  // A workspace of another flight is refused, not overwritten.
  const SimulatedFlight other = SimulateMockup(dir / "other", 320, 200, 8);
  m = MessageOf<InputError>(run(other.flight));
  EXPECT_NE(m.find("--from export"), std::string::npos) << m;
  EXPECT_EQ(io::ReadColmapText(ws + "/sparse/export").images.size(), 16u);
}

}  // namespace
}  // namespace flue::pipeline

namespace flue::pipeline {
namespace {

// Two height bands as two tasks of a job array: each a complete workspace
// with only its cameras, the merge once both are done.
TEST(DenseJob, HeightBandsRunAsSeparateJobsAndMerge) {
  TempDir dir;
  const SimulatedFlight sim =
      SimulateMockup(dir / "flight", 640, 400, 0, dir / "flight/ground_truth/trajectory.csv");
  DenseJobOptions o;
  o.every_nth = 4;  // to COLMAP; every pair to the CPU path (every second: 88 -> 65 % complete)
  o.bands = 2;      // meshed by flue_mesher
  o.band_overlap_m = 0.3;
  const std::string ws = dir / "ws";
  o.band = 2;
  EXPECT_TRUE(RunDenseJob(sim.flight, ws, o).summary_path.empty());  // band 1 is not done
  EXPECT_FALSE(fs::exists(ws + "/dense/meshed-flue.ply"));
  o.band = 1;
  const DenseJobSummary s = RunDenseJob(sim.flight, ws, o);
  ASSERT_EQ(s.summary_path, ws + "/summary.json");

  // Each band exported only the cameras in its height range (plus overlap).
  double top_of_1 = -1e9, bottom_of_2 = 1e9;
  for (int k = 1; k <= 2; ++k) {
    const io::ColmapModel m = io::ReadColmapText(BandWorkspace(ws, k) + "/sparse/export");
    ASSERT_GE(m.images.size(), 8u);
    for (const io::ColmapImage& image : m.images) {
      const double z = image.cam_from_world.inverse().translation().z();
      if (k == 1) top_of_1 = std::max(top_of_1, z);
      if (k == 2) bottom_of_2 = std::min(bottom_of_2, z);
    }
  }
  EXPECT_LT(bottom_of_2, top_of_1);               // they overlap...
  EXPECT_LT(top_of_1 - bottom_of_2, 0.6 + 0.25);  // ...by about 2 x 0.3 m (and a cam1 offset)

  const nlohmann::json merged = ReadJson(ws + "/summary.json");
  EXPECT_EQ(merged["mesh"]["path"], "dense/meshed-flue.ply");
  const io::Mesh mesh = io::ReadPly(ws + "/dense/meshed-flue.ply");
  std::size_t faces = 0;
  for (const nlohmann::json& b : merged["bands"]) faces += b["faces"].get<std::size_t>();
  EXPECT_EQ(mesh.faces.size(), faces);
  const double cut = merged["bands"][0]["keeps_z_m"][1].get<double>();
  EXPECT_EQ(merged["bands"][1]["keeps_z_m"][0].get<double>(), cut);
  std::vector<Eigen::Isometry3d> cams;
  const Eigen::Isometry3d body_from_cam0 =
      sim.flight.cameras[0].calibration.cam_from_body.inverse();
  for (const io::StereoPair& p : sim.flight.stereo_pairs)
    cams.push_back(sim.flight.BodyPoseAtFrame(0, p.frame0).world_from_body * body_from_cam0);
  const io::testing::WallAccuracy a =
      io::testing::MockupWallAccuracy(mesh, Eigen::Isometry3d::Identity(), *sim.flight.Rig(), cams);
  std::printf(
      "merged bands (cut at z = %.2f m): %zu faces, mean distance %.2f mm, completeness "
      "%.1f %%\n",
      cut, mesh.faces.size(), a.mean_mm, 100 * a.completeness);
  EXPECT_LE(a.mean_mm, 10.0);
  EXPECT_GE(a.completeness, 0.8);
}

// Issue 26: the dense job from flue fast's output. flue fast on the mock-up
// (its onboard poses, ~3 cm off), then `flue dense --from-fast`: no COLMAP
// sparse stage, the fast map's points as the sparse model, the CPU stereo at
// the refined poses, flue's mesher; the mesh against the true wall.
TEST(DenseJob, FromTheFastMapWithFluesMesherMeetsTheMockupTruth) {
  TempDir dir;
  const SimulatedFlight sim = SimulateMockup(dir / "flight", 960, 600);
  const std::string fast = dir / "fast";
  RunFastJob(sim.flight, fast, {});
  io::DatasetOptions d;
  d.root = sim.root;
  d.poses_path = fast + "/trajectory.tum";
  const io::Dataset flight = io::LoadDataset(d);
  DenseJobOptions o;
  o.from_fast = fast;
  const std::string ws = dir / "ws";
  const DenseJobSummary s = RunDenseJob(flight, ws, o);
  ASSERT_EQ(Ran(s), DenseStageNames(true, true, DenseMesher::kFlue));
  for (const DenseStageRecord& r : s.stages)
    std::printf("  %s: %.1f s\n", r.name.c_str(), r.seconds);
  EXPECT_FALSE(fs::exists(ws + "/database.db"));  // no COLMAP sparse stage ran

  // The sparse model: the fast map's points with their tracks. Where an
  // exported image is a fast keyframe's, the point's pixel there is where
  // the fast map observed it (its bundle adjustment's residual apart).
  const io::ColmapModel model = io::ReadColmapText(ws + "/sparse/fast");
  const io::ColmapModel map = io::ReadColmapText(fast + "/sparse");
  EXPECT_GT(model.points.size(), map.points.size() / 2);
  std::map<std::string, std::size_t> exported_by_file;
  for (std::size_t i = 0; i < model.images.size(); ++i) exported_by_file[model.images[i].name] = i;
  std::vector<double> offsets;
  for (const io::ColmapImage& image : map.images) {
    const std::string name =
        "cam" + std::to_string(image.camera) + "/" + fs::path(image.name).filename().string();
    const auto it = exported_by_file.find(name);
    if (it == exported_by_file.end()) continue;
    const io::ColmapImage& ours = model.images[it->second];
    std::map<Eigen::Vector3d, Eigen::Vector2d,
             bool (*)(const Eigen::Vector3d&, const Eigen::Vector3d&)>
        pixel_of([](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
          return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
        });
    for (const io::ColmapImage::Keypoint& k : ours.keypoints)
      pixel_of[model.points[static_cast<std::size_t>(k.point)].position] = k.pixel;
    for (const io::ColmapImage::Keypoint& k : image.keypoints) {
      if (k.point < 0) continue;
      const auto p = pixel_of.find(map.points[static_cast<std::size_t>(k.point)].position);
      if (p != pixel_of.end()) offsets.push_back((p->second - k.pixel).norm());
    }
  }
  ASSERT_GT(offsets.size(), 1000u);
  std::nth_element(offsets.begin(), offsets.begin() + offsets.size() / 2, offsets.end());
  std::printf(
      "fast_model: %zu points; %zu observations in shared keyframes, median %.2f px from "
      "the fast map's\n",
      model.points.size(), offsets.size(), offsets[offsets.size() / 2]);
  EXPECT_LT(offsets[offsets.size() / 2], 1.0);

  // image_undistorter carried the points and tracks into COLMAP's dense
  // workspace, where patch_match_stereo takes each image's depth range from
  // the points it observes.
  const io::ColmapModel undistorted = io::ReadColmapModel(ws + "/dense/sparse");
  EXPECT_EQ(undistorted.points.size(), model.points.size());
  std::size_t thin = 0;
  for (const io::ColmapImage& image : undistorted.images) thin += image.keypoints.size() < 100;
  EXPECT_EQ(thin, 0u) << "images observing fewer than 100 points";

  const nlohmann::json summary = ReadJson(ws + "/summary.json");
  EXPECT_EQ(summary["dense_input_model"], "sparse/fast");
  EXPECT_EQ(summary["mesh"]["path"], "dense/meshed-flue.ply");
  EXPECT_EQ(summary["sparse"], fs::weakly_canonical(fast).string());
  const io::Mesh mesh = io::ReadPly(ws + "/dense/meshed-flue.ply");
  // The fast map's frame onto the truth, by its keyframes (Horn).
  const io::testing::TruthAlignment aligned =
      io::testing::AlignToTruth(io::ReadPoseFile(fast + "/trajectory.tum"), sim.truth,
                                sim.flight.cameras[0].calibration.cam_from_body.inverse());
  const recon::TrajectoryError& ate = aligned.ate;
  const std::vector<Eigen::Isometry3d>& cams = aligned.true_world_from_cam0;
  const io::testing::WallAccuracy a =
      io::testing::MockupWallAccuracy(mesh, ate.truth_from_estimate, *sim.flight.Rig(), cams);
  std::printf(
      "fast ATE %.2f mm; dense mesh (flue_mesher): %zu vertices, %zu faces; mean distance to the "
      "true wall %.2f mm; completeness %.1f %% of %zu seen samples\n",
      1000 * ate.rmse_m, mesh.vertices.size(), mesh.faces.size(), a.mean_mm, 100 * a.completeness,
      a.seen);
  // As the COLMAP path's test on the true poses: <= 5 mm, >= 95 % within 3 cm.
  EXPECT_LE(a.mean_mm, 5.0);
  EXPECT_GE(a.completeness, 0.95);

  // Its deviation layer, on the true axis: the carved-out defects stand out.
  io::Mesh in_truth = mesh;
  for (Eigen::Vector3f& v : in_truth.vertices)
    v = (ate.truth_from_estimate * v.cast<double>()).cast<float>();
  ExpectCarvedOutDefectsStandOut(in_truth, dir / "wall", sim.root);

  // Another mesher redoes only its stage and the import.
  o.mesher = DenseMesher::kPoisson;
  o.poisson_depth = 8;
  EXPECT_EQ(Ran(RunDenseJob(flight, ws, o)),
            (std::vector<std::string>{"poisson_mesher", "import"}));
  EXPECT_EQ(ReadJson(ws + "/summary.json")["mesh"]["path"], "dense/meshed-poisson.ply");
}

}  // namespace
}  // namespace flue::pipeline

namespace flue::pipeline {
namespace {

// Where COLMAP has CUDA its dense stages run instead of flue's, and their
// output is checked too: this COLMAP is the real one for everything but its
// banner (it claims CUDA) and patch_match_stereo, which writes nothing and
// exits 0.
TEST(DenseJob, ColmapDenseStagesWithoutOutputFail) {
  const std::string colmap = io::FindProgram("colmap");
  ASSERT_FALSE(colmap.empty()) << "colmap is not installed (./scripts/setup.sh installs it)";
  TempDir dir;
  const SimulatedFlight sim = SimulateMockup(dir / "flight", 640, 400, 24);
  const std::string fake = dir / "colmap_with_cuda";
  io::testing::WriteFile(fake,
                         "#!/bin/sh\ncase \"$1\" in\n"
                         "  -h) echo 'COLMAP 3.8 -- (Commit Unknown on Unknown with CUDA)';;\n"
                         "  patch_match_stereo) echo 'Processing view 1 / 9';;\n"
                         "  *) exec " +
                             colmap + " \"$@\";;\nesac\n");
  fs::permissions(fake, fs::perms::owner_all);
  DenseJobOptions o;
  o.colmap = fake;
  o.every_nth = 1;
  const std::string ws = dir / "ws";
  const std::string m = MessageOf<Error>([&] { RunDenseJob(sim.flight, ws, o); });
  EXPECT_NE(m.find("dense stage patch_match_stereo: no geometric depth maps"), std::string::npos)
      << m;
  EXPECT_NE(m.find(ws + "/logs/patch_match_stereo.log"), std::string::npos) << m;
  const nlohmann::json state = ReadJson(ws + "/flue_dense.json");
  EXPECT_EQ(state["backend"], "colmap");
  EXPECT_TRUE(state["completed"].contains("image_undistorter"));
  EXPECT_FALSE(state["completed"].contains("patch_match_stereo"));
  EXPECT_NE(io::ReadTextFile(ws + "/logs/patch_match_stereo.log").find("--workspace_path"),
            std::string::npos);

  // The same workspace with COLMAP without CUDA: the sparse stages are kept
  // and flue's CPU path takes over the dense ones.
  o.colmap = "colmap";
  o.until = "cpu_stereo";
  EXPECT_EQ(Ran(RunDenseJob(sim.flight, ws, o)), (std::vector<std::string>{"cpu_stereo"}));
  EXPECT_GT(io::ReadPly(ws + "/dense/fused.ply").vertices.size(), 10000u);
}

}  // namespace
}  // namespace flue::pipeline
