#include "pipeline/fast_job.h"

#include <chrono>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "io/colmap_model.h"
#include "io/error.h"
#include "io/json_file.h"
#include "io/mesh.h"
#include "io/pose_file.h"
#include "io/stopwatch.h"
#include "reconstruction/height_field_mesh.h"
#include "reconstruction/texture.h"
#include "reconstruction/trajectory_error.h"

namespace flue::pipeline {
namespace {

io::ColmapModel SparseModel(const io::Dataset& flight, const recon::FastMap& map) {
  io::ColmapModel model;
  model.cameras = {map.rig.cam0, map.rig.cam1};
  const Eigen::Isometry3d cam_from_cam0[2] = {Eigen::Isometry3d::Identity(),
                                              map.rig.cam1_from_cam0};
  // Image 2k is keyframe k's cam0, 2k + 1 its cam1.
  for (const recon::Keyframe& k : map.keyframes) {
    const io::StereoPair& pair = flight.stereo_pairs[k.pair];
    for (int c = 0; c < 2; ++c) {
      const io::CameraStream& stream = flight.cameras[static_cast<std::size_t>(c)];
      io::ColmapImage image;
      const std::size_t frame = c == 0 ? pair.frame0 : pair.frame1;
      image.name = stream.RelativePath(frame);
      image.camera = c;
      image.cam_from_world = cam_from_cam0[c] * k.world_from_cam0.inverse();
      model.images.push_back(image);
    }
  }
  for (std::size_t t = 0; t < map.tracks.size(); ++t) {
    const recon::Track& track = map.tracks[t];
    io::ColmapPoint point;
    point.position = map.points[t];
    point.rgb = map.keyframes[static_cast<std::size_t>(track.keyframe)]
                    .features.rgb[static_cast<std::size_t>(track.feature)];
    double error_sum = 0;
    for (const recon::Observation& ob : track.observations) {
      io::ColmapImage& image = model.images[static_cast<std::size_t>(2 * ob.keyframe + ob.camera)];
      const io::Camera& camera = ob.camera == 0 ? map.rig.cam0 : map.rig.cam1;
      const auto projected = camera.Project(image.cam_from_world * point.position);
      error_sum += projected ? (*projected - ob.pixel).norm() : 0;
      point.track.push_back(
          {2 * ob.keyframe + ob.camera, static_cast<int>(image.keypoints.size())});
      image.keypoints.push_back({ob.pixel, static_cast<std::int64_t>(t)});
    }
    point.error_px =
        error_sum / static_cast<double>(std::max<std::size_t>(1, track.observations.size()));
    model.points.push_back(point);
  }
  return model;
}

// The ATE of the onboard and the refined keyframe positions against `truth`.
void TrajectoryError(const io::Dataset& flight, const recon::FastMap& map,
                     const io::Trajectory& truth, FastJobSummary& s) {
  const Eigen::Isometry3d cam0_from_body = flight.cameras[0].calibration.cam_from_body;
  std::vector<Eigen::Vector3d> onboard, estimate, reference;
  for (const recon::Keyframe& k : map.keyframes) {
    const io::PoseSample t = truth.At(k.t_ns, 1'000'000'000);
    if (t.status != io::PoseLookup::kOk) continue;
    reference.push_back(t.world_from_body.translation());
    onboard.push_back((k.prior_world_from_cam0 * cam0_from_body).translation());
    estimate.push_back((k.world_from_cam0 * cam0_from_body).translation());
  }
  if (reference.size() < 3) return;
  s.onboard_ate_m = recon::AbsoluteTrajectoryError(onboard, reference).rmse_m;
  s.refined_ate_m = recon::AbsoluteTrajectoryError(estimate, reference).rmse_m;
}

}  // namespace

std::string FastJobOptions::Check() const {
  if (std::string e = map.Check(); !e.empty()) return e;
  if (std::string e = mesh.Check(); !e.empty()) return e;
  return texture.Check();
}

FastModel FinishFastModel(const io::Dataset& flight, recon::FastMap map, const FastJobOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  FastModel m{std::move(map), {}, {}, {}, {}, {}};
  const recon::FastMap& fast = m.map;
  FastJobSummary& s = m.summary;
  // The wall mesh from the keyframes' dense stereo points.
  ReportProgress(o.progress, {"mesh", 0, 1});
  std::vector<Eigen::Vector3d> dense;
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> dense_rgb;
  for (const recon::Keyframe& k : fast.keyframes)
    for (std::size_t i = 0; i < k.features.dense_cam0.size(); ++i) {
      dense.push_back(k.world_from_cam0 * k.features.dense_cam0[i]);
      dense_rgb.push_back(k.features.dense_rgb[i]);
    }
  m.mesh = recon::HeightFieldMesh(dense, dense_rgb, o.mesh, &m.mesh_layout);
  s.mesh_vertices = m.mesh.vertices.size();
  s.mesh_faces = m.mesh.faces.size();

  const auto texture_start = std::chrono::steady_clock::now();
  if (o.devignette_texture) {
    try {
      DevignetteOptions d = o.devignette;
      d.progress = o.progress;
      m.vignetting = EstimateVignetting(flight, SparseModel(flight, fast), d);
      s.texture_devignetted = true;
      s.colour_distance_before = m.vignetting->summary.median_distance_before;
      s.colour_distance_after = m.vignetting->summary.median_distance_after;
    } catch (const InputError& e) {
      s.devignette_problem = e.what();
    }
  }
  ReportProgress(o.progress, {"texture", 0, 1});
  const recon::ColourImageSource images = [&](int k) {
    cv::Mat image = flight.cameras[0].frames.Load(
        flight.stereo_pairs[fast.keyframes[static_cast<std::size_t>(k)].pair].frame0);
    if (!m.vignetting) return image;
    cv::Mat corrected;
    m.vignetting->cameras[0].Apply(image, corrected);
    return corrected;
  };
  m.texture =
      recon::TextureWall(m.mesh, m.mesh_layout, fast.keyframes, fast.rig.cam0, images, o.texture);
  for (const int k : m.texture.face_keyframe) s.textured_faces += k >= 0 ? 1 : 0;
  s.atlas_width_px = m.texture.atlas.cols;
  s.seam_samples = m.texture.seam_samples;
  s.seam_step_before = m.texture.seam_step_before;
  s.seam_step_after = m.texture.seam_step_after;
  s.atlas_height_px = m.texture.atlas.rows;
  s.seconds_texture = SecondsSince(texture_start);

  s.map = fast.summary;
  s.tracks = fast.tracks.size();
  for (const recon::Keyframe& k : fast.keyframes) s.map_points += k.features.size();
  s.refined_cameras = {fast.rig.cam0, fast.rig.cam1};
  s.mesh = m.mesh_layout;
  s.mesh.vertex_node.clear();
  s.mesh.face_cell.clear();
  s.poses_file = flight.poses_file;
  if (o.truth) {
    TrajectoryError(flight, fast, *o.truth, s);
    s.truth_file = o.truth_file;
  }
  s.seconds_total = SecondsSince(start);
  return m;
}

FastModel BuildFastModel(const io::Dataset& flight, const FastJobOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  recon::FastMapOptions map_options = o.map;
  map_options.progress = o.progress;
  FastModel m = FinishFastModel(flight, recon::BuildFastMap(flight, map_options), o);
  m.summary.seconds_total = SecondsSince(start);
  return m;
}

void WriteFastOutputs(const std::string& out_dir, const io::Dataset& flight,
                      const FastModel& model) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw IoError(out_dir + ": cannot create: " + ec.message());
  const recon::FastMap& map = model.map;
  const Eigen::Isometry3d cam0_from_body = flight.cameras[0].calibration.cam_from_body;
  std::vector<io::StampedPose> poses;
  for (const recon::Keyframe& k : map.keyframes)
    poses.push_back({k.t_ns, k.world_from_cam0 * cam0_from_body});
  const io::Trajectory refined(poses);
  io::WriteTumPoses(out_dir + "/trajectory.tum", refined);
  io::WriteEurocPoses(out_dir + "/trajectory.csv", refined);

  io::Mesh cloud;
  for (const recon::Keyframe& k : map.keyframes)
    for (std::size_t i = 0; i < k.features.size(); ++i) {
      cloud.vertices.push_back((k.world_from_cam0 * k.features.point_cam0[i]).cast<float>());
      cloud.colors.push_back(k.features.rgb[i]);
    }
  io::WritePly(out_dir + "/map_points.ply", cloud);
  io::WritePly(out_dir + "/mesh.ply", model.mesh);
  recon::WriteTexturedObj(out_dir + "/mesh_textured", model.mesh, model.texture);
  if (model.vignetting) WriteVignettingFiles(out_dir + "/devignette", *model.vignetting);
  io::WriteColmapText(out_dir + "/sparse", SparseModel(flight, map));
  io::WriteJsonFile(out_dir + "/summary.json", ToJson(model.summary));
}

FastJobSummary RunFastJob(const io::Dataset& flight, const std::string& out_dir,
                          const FastJobOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  FastModel model = BuildFastModel(flight, options);
  ReportProgress(options.progress, {"files", 0, 1});
  model.summary.seconds_total = SecondsSince(start);
  WriteFastOutputs(out_dir, flight, model);
  ReportProgress(options.progress, {"files", 1, 1});
  return model.summary;
}

nlohmann::json ToJson(const FastJobSummary& out) {
  const recon::FastMapSummary& s = out.map;
  nlohmann::json j;
  j["poses_file"] = out.poses_file;
  j["prior"] = s.prior;
  if (s.tracking) {
    const recon::StereoInertialSummary& t = *s.tracking;
    j["tracking"] = {{"pairs", t.pairs},
                     {"tracked", t.tracked},
                     {"lost", t.lost},
                     {"mean_inliers", t.mean_inliers},
                     {"seconds", t.seconds}};
  }
  if (s.bundle.imu_factors > 0) {
    const auto vec = [](const Eigen::Vector3d& v) {
      return std::vector<double>{v.x(), v.y(), v.z()};
    };
    j["imu"] = {{"factors", s.bundle.imu_factors},
                {"gravity_refined_deg", s.bundle.gravity_tilt_deg},
                {"first_gyro_bias_rad_s", vec(s.bundle.first_gyro_bias_rad_s)},
                {"first_accel_bias_m_s2", vec(s.bundle.first_accel_bias_m_s2)}};
  }
  j["truth_file"] = out.truth_file.empty() ? nlohmann::json() : nlohmann::json(out.truth_file);
  j["stereo_pairs"] = s.pairs;
  j["keyframes"] = s.keyframes;
  j["skipped"] = s.skipped;
  j["map_points"] = out.map_points;
  j["tracks"] = out.tracks;
  j["mesh"] = {{"mesher", "height field over the fitted axis (screened Poisson on the wall grid)"},
               {"points", out.mesh.points},
               {"outliers", out.mesh.outliers},
               {"vertices", out.mesh_vertices},
               {"faces", out.mesh_faces},
               {"grid", {out.mesh.grid_columns, out.mesh.grid_rows}},
               {"seconds", out.mesh.seconds}};
  j["texture"] = {
      {"rule", "each triangle from the keyframe where it projects largest"},
      {"textured_faces", out.textured_faces},
      {"atlas_px", {out.atlas_width_px, out.atlas_height_px}},
      {"devignetted", out.texture_devignetted},
      {"devignette_problem", out.devignette_problem},
      {"colour_distance_median", {out.colour_distance_before, out.colour_distance_after}},
      {"seam_levelling",
       {{"samples", out.seam_samples},
        {"median_step_before", out.seam_step_before},
        {"median_step_after", out.seam_step_after}}},
      {"seconds", out.seconds_texture}};
  std::size_t loops = 0;
  for (const recon::KeyframeLink& l : s.tracks.links) loops += l.loop ? 1 : 0;
  j["links"] = {{"verified", s.tracks.links.size()},
                {"loop_closures", loops},
                {"attempted", s.tracks.attempted_pairs},
                {"loop_candidates", s.tracks.loop_pairs}};
  for (const recon::BundlePass& p : s.bundle.passes)
    j["bundle_adjustment"].push_back({{"pass", p.name},
                                      {"initial_rms_px", p.initial_rms_px},
                                      {"final_rms_px", p.final_rms_px},
                                      {"iterations", p.iterations},
                                      {"seconds", p.seconds},
                                      {"kept", p.accepted},
                                      {"ceres", p.report}});
  j["observations"] = {{"used", s.bundle.observations},
                       {"outliers", s.bundle.outliers},
                       {"inlier_rms_px", s.bundle.inlier_rms_px}};
  for (const io::Camera& c : out.refined_cameras) {
    const io::PinholeIntrinsics& k = c.intrinsics();
    j["refined_intrinsics"].push_back(
        {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}, {"distortion", c.coeffs()}});
  }
  j["seconds"] = {{"keyframes_and_stereo", s.seconds_features},
                  {"matching", s.seconds_matching},
                  {"bundle_adjustment", s.seconds_bundle},
                  {"total", out.seconds_total}};
  if (out.onboard_ate_m && out.refined_ate_m)
    j["ate_m"] = {{"metric", "RMSE of keyframe body positions after Horn alignment, no scale"},
                  {"onboard_is", s.prior},
                  {"onboard", *out.onboard_ate_m},
                  {"refined", *out.refined_ate_m}};
  return j;
}

}  // namespace flue::pipeline
