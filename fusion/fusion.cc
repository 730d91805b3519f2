#include "fusion/fusion.h"

#include <algorithm>
#include <cmath>

#include "fusion/imu_carry.h"
#include "fusion/pose_average.h"
#include "io/error.h"
#include "io/stopwatch.h"
#include "reconstruction/imu_preintegration.h"

namespace flue::fusion {

namespace {

constexpr double kDeg = M_PI / 180;
// Median of the norm of a 3-vector of unit-variance Gaussians (chi with 3 dof).
constexpr double kChi3Median = 1.5382;


// States at `times` from the average, nearest pose where the average has none;
// velocities by differences, biases zero.
std::vector<SmootherState> InitialStates(const io::Trajectory& average,
                                         const std::vector<std::int64_t>& times) {
  if (average.empty()) throw InputError("fusion: no source has a pose inside the fused span");
  const auto& poses = average.poses();
  std::vector<SmootherState> states(times.size());
  std::size_t j = 0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    while (j + 1 < poses.size() &&
           std::llabs(poses[j + 1].t_ns - times[k]) <= std::llabs(poses[j].t_ns - times[k]))
      ++j;
    states[k].t_ns = times[k];
    states[k].rotation = Eigen::Quaterniond(poses[j].world_from_body.linear());
    states[k].position = poses[j].world_from_body.translation();
  }
  for (std::size_t k = 0; k < states.size(); ++k) {
    const std::size_t a = k > 0 ? k - 1 : k, b = k + 1 < states.size() ? k + 1 : k;
    const double dt = (states[b].t_ns - states[a].t_ns) * 1e-9;
    states[k].velocity = (states[b].position - states[a].position) / dt;
  }
  return states;
}

std::vector<RowResidual> AbsoluteResiduals(const io::Trajectory& fused, const PoseSource& source) {
  std::vector<RowResidual> out;
  for (const io::StampedPose& row : source.poses.poses()) {
    RowResidual residual;
    if (ResidualAt(fused, row, &residual)) out.push_back(residual);
  }
  return out;
}

// The source's motion over each state interval against the fused one, per sqrt(s).
std::vector<RowResidual> RelativeResiduals(const io::Trajectory& fused, const PoseSource& source) {
  std::vector<RowResidual> out;
  const std::int64_t max_gap = MaxGapNs(source.poses);
  const auto& states = fused.poses();
  for (std::size_t k = 0; k + 1 < states.size(); ++k) {
    const auto a = SourcePoseAt(source.poses, states[k].t_ns, max_gap);
    const auto b = SourcePoseAt(source.poses, states[k + 1].t_ns, max_gap);
    if (!a || !b) continue;
    const Eigen::Isometry3d measured = a->inverse() * *b;
    const Eigen::Isometry3d fused_motion =
        states[k].world_from_body.inverse() * states[k + 1].world_from_body;
    const double root_dt = std::sqrt((states[k + 1].t_ns - states[k].t_ns) * 1e-9);
    const Eigen::Vector3d rotation =
        recon::LogSO3(fused_motion.linear().transpose() * measured.linear());
    RowResidual e;
    e.t_ns = states[k + 1].t_ns;
    e.position_m = (measured.translation() - fused_motion.translation()).norm() / root_dt;
    e.rotation_rad = rotation.norm() / root_dt;
    e.yaw_rad = rotation.z();
    out.push_back(e);
  }
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Robust per-axis deviations from the residual norms' medians.
SourceNoise EstimateNoise(const std::vector<RowResidual>& residuals, const SourceNoise& fallback) {
  if (residuals.size() < 10) return fallback;
  std::vector<double> p, r;
  for (const RowResidual& e : residuals) {
    p.push_back(e.position_m);
    r.push_back(e.rotation_rad);
  }
  return {std::max(5e-4, Median(p) / kChi3Median), std::max(0.02 * kDeg, Median(r) / kChi3Median)};
}

// `fused` at the output rate for the rows; `states` for the motions of relative sources.
SourceReport Report(const io::Trajectory& fused, const io::Trajectory& states,
                    const PoseSource& source, const SourceNoise& noise, const FusionOptions& o) {
  SourceReport report;
  report.name = source.name;
  report.file = source.file;
  report.rows = source.poses.size();
  report.rate_hz = RowRateHz(source.poses);
  report.time_offset_s = source.time_offset_s;
  report.noise = noise;
  report.relative = source.relative;
  const std::vector<RowResidual> absolute = AbsoluteResiduals(fused, source);
  report.rows_used = absolute.size();
  const std::vector<RowResidual> residuals =
      source.relative ? RelativeResiduals(states, source) : absolute;
  // The thresholds: absolute noise, or for motions the walk densities (per sqrt(s)).
  const SourceNoise n =
      source.relative ? SourceNoise{noise.walk_position_m, noise.walk_rotation_rad} : noise;
  double p2 = 0, r2 = 0, ip2 = 0, ir2 = 0;
  std::size_t inliers = 0;
  OutlierEpisode episode;
  double yaw_sum = 0;
  const auto close_episode = [&] {
    if (episode.rows >= static_cast<std::size_t>(o.episode_min_rows)) {
      episode.mean_yaw_deg = yaw_sum / static_cast<double>(episode.rows) / kDeg;
      report.episodes.push_back(episode);
    }
    episode = {};
    yaw_sum = 0;
  };
  const auto merge_ns = static_cast<std::int64_t>(o.episode_merge_s * 1e9);
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    const RowResidual& e = residuals[i];
    p2 += e.position_m * e.position_m;
    r2 += e.rotation_rad * e.rotation_rad;
    const bool outlier = e.position_m > o.outlier_sigmas * n.position_m ||
                         e.rotation_rad > o.outlier_sigmas * n.rotation_rad;
    if (!outlier) {
      ip2 += e.position_m * e.position_m;
      ir2 += e.rotation_rad * e.rotation_rad;
      ++inliers;
      continue;
    }
    ++report.outlier_rows;
    const std::int64_t t = e.t_ns;
    if (episode.rows > 0 && t - episode.end_ns > merge_ns) close_episode();
    if (episode.rows == 0) episode.start_ns = t;
    episode.end_ns = t;
    ++episode.rows;
    episode.max_rotation_deg = std::max(episode.max_rotation_deg, e.rotation_rad / kDeg);
    episode.max_position_m = std::max(episode.max_position_m, e.position_m);
    yaw_sum += e.yaw_rad;
  }
  close_episode();
  const auto rms = [](double sum, std::size_t count) {
    return count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
  };
  if (source.relative) {
    report.walk_position_rms = rms(p2, residuals.size());
    report.walk_rotation_rms_deg = rms(r2, residuals.size()) / kDeg;
    p2 = r2 = 0;
    for (const RowResidual& e : absolute) {
      p2 += e.position_m * e.position_m;
      r2 += e.rotation_rad * e.rotation_rad;
    }
  }
  report.position_rms_m = rms(p2, absolute.size());
  report.rotation_rms_deg = rms(r2, absolute.size()) / kDeg;
  report.inlier_position_rms = rms(ip2, inliers);
  report.inlier_rotation_rms_deg = rms(ir2, inliers) / kDeg;
  return report;
}

// The second pass's noise: what a source did not give, from the first pass's residuals.
// A relative source's absolute noise (for the baselines) is always estimated.
void EstimateSourceNoise(const std::vector<PoseSource>& sources, const io::Trajectory& fused,
                         std::vector<SourceNoise>& noise) {
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const PoseSource& s = sources[i];
    const bool given_p = s.position_sigma_m > 0, given_r = s.rotation_sigma_deg > 0;
    const SourceNoise absolute = EstimateNoise(AbsoluteResiduals(fused, s), noise[i]);
    if (s.relative || !given_p) noise[i].position_m = absolute.position_m;
    if (s.relative || !given_r) noise[i].rotation_rad = absolute.rotation_rad;
    if (!s.relative) continue;
    const SourceNoise walk = EstimateNoise(RelativeResiduals(fused, s), noise[i]);
    if (!given_p) noise[i].walk_position_m = walk.position_m;
    if (!given_r) noise[i].walk_rotation_rad = walk.rotation_rad;
  }
}

io::Trajectory ShiftedBy(const io::Trajectory& t, double offset_s) {
  const auto shift = static_cast<std::int64_t>(std::llround(offset_s * 1e9));
  std::vector<io::StampedPose> poses = t.poses();
  for (io::StampedPose& p : poses) p.t_ns += shift;
  return io::Trajectory(std::move(poses));
}

}  // namespace

std::string FusionOptions::Check() const {
  if (!(state_rate_hz == 0 || (state_rate_hz >= 0.5 && state_rate_hz <= 200)))
    return "state rate must be 0 (automatic) or in [0.5, 200] Hz";
  if (noise_passes < 1 || noise_passes > 2) return "noise passes must be 1 or 2";
  if (!(default_noise.position_m > 0 && default_noise.rotation_rad > 0 &&
        default_noise.walk_position_m > 0 && default_noise.walk_rotation_rad > 0))
    return "default source noise must be positive";
  if (!(robust_scale > 0)) return "robust scale must be positive";
  if (!(outlier_sigmas > 0)) return "outlier threshold must be positive";
  if (!(episode_merge_s >= 0) || episode_min_rows < 1)
    return "episode merge time must not be negative and episodes need at least one row";
  if (!(output_rate_hz >= 0 && output_rate_hz <= 1000))
    return "output rate must be in [0, 1000] Hz";
  if (max_iterations < 1) return "the smoother needs at least one iteration";
  return {};
}

bool ResidualAt(const io::Trajectory& trajectory, const io::StampedPose& row, RowResidual* out) {
  const io::PoseSample s = trajectory.At(row.t_ns, 1'000'000'000);
  if (s.status != io::PoseLookup::kOk) return false;
  out->t_ns = row.t_ns;
  out->position_m = (row.world_from_body.translation() - s.world_from_body.translation()).norm();
  out->rotation_rad =
      recon::LogSO3(s.world_from_body.linear().transpose() * row.world_from_body.linear()).norm();
  out->yaw_rad =
      WrapAngle(YawRad(row.world_from_body.linear()) - YawRad(s.world_from_body.linear()));
  return true;
}

std::vector<std::int64_t> SpanTimes(const FusionInput& input, double rate_hz) {
  const bool imu = !input.imu.empty();
  CheckOverlap(input.sources, imu ? input.imu.front().t_ns : 0, imu ? input.imu.back().t_ns : 0);
  if (input.sources.empty()) throw InputError("fusion needs at least one pose source");
  std::int64_t t0 = INT64_MAX, t1 = INT64_MIN;
  for (const PoseSource& s : input.sources) {
    t0 = std::min(t0, s.poses.start_ns());
    t1 = std::max(t1, s.poses.end_ns());
  }
  if (imu) {
    t0 = std::max(t0, input.imu.front().t_ns);
    t1 = std::min(t1, input.imu.back().t_ns);
  }
  const auto count = static_cast<std::size_t>(std::floor((t1 - t0) * 1e-9 * rate_hz)) + 1;
  if (count < 2) {
    throw InputError("fusion: the sources (and IMU) share only " +
                     std::to_string((t1 - t0) * 1e-9) + " s, less than two states");
  }
  std::vector<std::int64_t> times(count);
  for (std::size_t k = 0; k < count; ++k)
    times[k] = t0 + std::llround(static_cast<double>(k) * 1e9 / rate_hz);
  return times;
}

FusionResult Fuse(const FusionInput& given, const FusionOptions& o) {
  // Sources whose clock offset is estimated are shifted by it after each pass (a copy).
  FusionInput shifted;
  const bool any_offset = std::any_of(given.sources.begin(), given.sources.end(),
                                      [](const PoseSource& s) { return s.estimate_time_offset; });
  if (any_offset) shifted = given;
  const FusionInput& input = any_offset ? shifted : given;
  std::vector<double> offsets_s(given.sources.size(), 0.0);
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const double rate_hz = o.state_rate_hz > 0 ? o.state_rate_hz : input.imu.empty() ? 10 : 2;
  const std::vector<std::int64_t> times = SpanTimes(input, rate_hz);
  const std::vector<std::int64_t> output_times =
      o.output_rate_hz > 0 ? SpanTimes(input, o.output_rate_hz) : times;
  std::vector<SourceNoise> noise;
  for (const PoseSource& s : input.sources) {
    SourceNoise n = o.default_noise;
    double& position = s.relative ? n.walk_position_m : n.position_m;
    double& rotation = s.relative ? n.walk_rotation_rad : n.rotation_rad;
    if (s.position_sigma_m > 0) position = s.position_sigma_m;
    if (s.rotation_sigma_deg > 0) rotation = s.rotation_sigma_deg * kDeg;
    noise.push_back(n);
  }
  FusionResult result;
  result.state_rate_hz = rate_hz;
  ReportProgress(o.progress, {"averaging", 0, 1});
  result.initial = VarianceWeightedAverage(input.sources, noise, times);
  std::vector<SmootherState> states = InitialStates(result.initial, times);
  const SmootherState start = states.front();
  const auto started = SteadyClock::now();
  for (int pass = 1; pass <= o.noise_passes; ++pass) {
    SmootherOptions so;
    so.robust_scale = o.robust_scale;
    so.max_iterations = o.max_iterations;
    so.threads = o.threads;
    so.stage = "smoothing (pass " + std::to_string(pass) + ")";
    so.progress = o.progress;
    const SmootherResult r = Smooth(input, noise, states, so);
    for (std::size_t i = 0; any_offset && i < input.sources.size(); ++i) {
      if (r.time_offsets_s[i] == 0) continue;
      offsets_s[i] += r.time_offsets_s[i];
      shifted.sources[i].poses = ShiftedBy(shifted.sources[i].poses, r.time_offsets_s[i]);
    }
    states = r.states;
    result.iterations += r.iterations;
    result.final_cost = r.final_cost;
    result.pose_factors = r.pose_factors;
    result.imu_factors = r.imu_factors;
    result.passes = pass;
    if (pass == o.noise_passes) break;
    EstimateSourceNoise(input.sources, ToTrajectory(states), noise);
  }
  result.seconds_smoother = SecondsSince(started);
  result.states = states;
  result.fused = DenseTrajectory(input, states, output_times);
  const io::Trajectory sparse = ToTrajectory(states);
  for (std::size_t i = 0; i < input.sources.size(); ++i) {
    SourceReport report = Report(result.fused, sparse, input.sources[i], noise[i], o);
    report.noise_estimated = o.noise_passes > 1 && !(input.sources[i].position_sigma_m > 0 &&
                                                     input.sources[i].rotation_sigma_deg > 0);
    report.time_offset_s += offsets_s[i];
    report.time_offset_estimated =
        input.sources[i].estimate_time_offset && !input.imu.empty() && !input.sources[i].relative;
    result.sources.push_back(std::move(report));
  }
  if (!o.baselines) return result;
  auto t = SteadyClock::now();
  ReportProgress(o.progress, {"averaging", 1, 1});
  result.average = VarianceWeightedAverage(input.sources, noise, output_times);
  result.seconds_average = SecondsSince(t);
  if (!input.imu.empty()) {
    ReportProgress(o.progress, {"kalman filter", 0, 1});
    t = SteadyClock::now();
    const KalmanResult k = KalmanFilter(input, noise, start, output_times, o.kalman);
    result.kalman = k.trajectory;
    result.kalman_rejected = k.rejected;
    result.seconds_kalman = SecondsSince(t);
    ReportProgress(o.progress, {"kalman filter", 1, 1});
  }
  return result;
}

}  // namespace flue::fusion
