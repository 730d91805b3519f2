// report.json of `flue fuse` (pipeline/fuse_job.h).

#include <cmath>

#include "pipeline/fuse_job.h"

namespace flue::pipeline {

namespace {

constexpr double kDeg = 180 / M_PI;

nlohmann::json SourceJson(const fusion::SourceReport& s, std::int64_t t0_ns) {
  nlohmann::json episodes = nlohmann::json::array();
  for (const fusion::OutlierEpisode& e : s.episodes) {
    episodes.push_back({{"start_s", (e.start_ns - t0_ns) * 1e-9},
                        {"end_s", (e.end_ns - t0_ns) * 1e-9},
                        {"start_ns", e.start_ns},
                        {"end_ns", e.end_ns},
                        {"rows", e.rows},
                        {"max_rotation_deg", e.max_rotation_deg},
                        {"max_position_m", e.max_position_m},
                        {"mean_yaw_deg", e.mean_yaw_deg}});
  }
  nlohmann::json j = {
      {"name", s.name},
      {"file", s.file},
      {"kind", s.relative ? "relative (odometry)" : "absolute"},
      {"rows", s.rows},
      {"rows_used", s.rows_used},
      {"rate_hz", s.rate_hz},
      {"time_offset_s", s.time_offset_s},
      {"time_offset_estimated", s.time_offset_estimated},
      {"noise_estimated", s.noise_estimated},
      {"noise",
       {{"position_m", s.noise.position_m}, {"rotation_deg", s.noise.rotation_rad * kDeg}}},
      {"residual_rms", {{"position_m", s.position_rms_m}, {"rotation_deg", s.rotation_rms_deg}}},
      {"inlier_residual_rms",
       {{"position", s.inlier_position_rms}, {"rotation_deg", s.inlier_rotation_rms_deg}}},
      {"outlier_rows", s.outlier_rows},
      {"outlier_episodes", episodes}};
  if (s.relative) {
    j["walk_noise"] = {{"position_m_per_sqrt_s", s.noise.walk_position_m},
                       {"rotation_deg_per_sqrt_s", s.noise.walk_rotation_rad * kDeg}};
    j["walk_residual_rms"] = {{"position_m_per_sqrt_s", s.walk_position_rms},
                              {"rotation_deg_per_sqrt_s", s.walk_rotation_rms_deg}};
    j["outliers_are"] = "state intervals whose motion disagrees with the fused one";
  }
  return j;
}

}  // namespace

nlohmann::json ToJson(const FuseJobOptions& o, const FuseJobSummary& summary) {
  const fusion::FusionResult& r = summary.result;
  const std::int64_t t0 = r.fused.start_ns();
  nlohmann::json sources = nlohmann::json::array();
  for (std::size_t i = 0; i < r.sources.size(); ++i) {
    nlohmann::json source = SourceJson(r.sources[i], t0);
    const Eigen::Isometry3d& e = o.sources[i].body_from_sensor;
    const Eigen::Quaterniond q(e.linear());
    source["body_from_sensor"] = {
        {"translation_m", {e.translation().x(), e.translation().y(), e.translation().z()}},
        {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
    sources.push_back(source);
  }
  nlohmann::json accuracy = nlohmann::json::object();
  for (const MethodAccuracy& m : summary.accuracy) {
    const fusion::Accuracy& a = m.accuracy;
    accuracy[m.method] = {{"poses", a.poses},
                          {"ate_rmse_m", a.ate_rmse_m},
                          {"ate_max_m", a.ate_max_m},
                          {"yaw_rms_deg", a.yaw_rms_deg},
                          {"yaw_max_deg", a.yaw_max_deg},
                          {"yaw_max_at_s", a.yaw_max_at_s}};
  }
  nlohmann::json j;
  j["span"] = {{"start_ns", t0},
               {"end_ns", r.fused.end_ns()},
               {"duration_s", (r.fused.end_ns() - t0) * 1e-9}};
  j["imu"] = o.imu_dir.empty() ? nlohmann::json(nullptr)
                               : nlohmann::json{{"folder", o.imu_dir},
                                                {"samples", summary.imu_samples},
                                                {"rate_hz", summary.imu_rate_hz}};
  j["truth"] = o.truth_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.truth_path);
  j["sources"] = sources;
  j["methods"] = {
      {"fused",
       {{"what",
         "batch smoother: Ceres factor graph, IMU preintegration factors, Cauchy pose "
         "factors, noise estimated in a second pass"},
        {"file", "fused.csv"},
        {"poses", r.fused.size()},
        {"passes", r.passes},
        {"iterations", r.iterations},
        {"final_cost", r.final_cost},
        {"pose_factors", r.pose_factors},
        {"imu_factors", r.imu_factors},
        {"seconds", r.seconds_smoother}}},
      {"kalman",
       {{"what", "error-state Kalman filter, causal, IMU propagation, chi-square gate"},
        {"file", r.kalman.empty() ? "" : "baselines/kalman.tum"},
        {"poses", r.kalman.size()},
        {"rejected_rows", r.kalman_rejected},
        {"seconds", r.seconds_kalman}}},
      {"average",
       {{"what",
         "variance-weighted average of the sources (eq. (11)), rotations by Lie-algebra "
         "averaging"},
        {"file", r.average.empty() ? "" : "baselines/average.tum"},
        {"poses", r.average.size()},
        {"seconds", r.seconds_average}}}};
  j["accuracy"] = accuracy;
  j["options"] = {{"state_rate_hz", r.state_rate_hz},
                  {"noise_passes", o.fusion.noise_passes},
                  {"robust_scale", o.fusion.robust_scale},
                  {"outlier_sigmas", o.fusion.outlier_sigmas},
                  {"episode_merge_s", o.fusion.episode_merge_s}};
  j["seconds_total"] = summary.seconds_total;
  return j;
}

}  // namespace flue::pipeline
