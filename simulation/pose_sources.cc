#include "simulation/pose_sources.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/json_file.h"
#include "io/pose_file.h"
#include "simulation/noise.h"

namespace flue::sim {

namespace {

constexpr double kDeg = M_PI / 180;

Eigen::Matrix3d RotZ(double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Eigen::Matrix3d SmallRotation(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle == 0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
}

// Row times of a source: t = phase + k / rate inside [0, duration].
std::vector<double> RowTimes(double rate_hz, double phase_s, double duration_s) {
  std::vector<double> times;
  for (std::size_t k = 0;; ++k) {
    const double t = phase_s + static_cast<double>(k) / rate_hz;
    if (t > duration_s) break;
    times.push_back(t);
  }
  return times;
}

std::int64_t Stamp(std::int64_t start_ns, double t_s) {
  return start_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9));
}

std::vector<YawEpisode> DrawEpisodes(const LaserSourceOptions& o, double duration_s,
                                     std::uint64_t seed) {
  std::vector<YawEpisode> episodes;
  const auto u = [&](std::size_t k, std::uint64_t c) { return Uniform(Hash(seed, k, c)); };
  double t = 0;
  for (std::size_t k = 0;; ++k) {
    t += o.episode_gap_min_s + (o.episode_gap_max_s - o.episode_gap_min_s) * u(k, 0);
    const double length = o.episode_min_s + (o.episode_max_s - o.episode_min_s) * u(k, 1);
    if (t + length > duration_s) break;
    const double size = o.episode_max_deg * (0.5 + 0.5 * u(k, 2));
    episodes.push_back({t, t + length, u(k, 3) < 0.5 ? -size : size});
    t += length;
  }
  return episodes;
}

// The misregistration at t: a trapezoid per episode.
double EpisodeYawDeg(const std::vector<YawEpisode>& episodes, double ramp_s, double t) {
  for (const YawEpisode& e : episodes) {
    if (t <= e.start_s || t >= e.end_s) continue;
    const double in = std::min(t - e.start_s, e.end_s - t);
    return e.yaw_deg * std::min(1.0, in / ramp_s);
  }
  return 0;
}

io::Trajectory Laser(const HelixPath& path, std::int64_t start_ns, double duration_s,
                     const LaserSourceOptions& o, const std::vector<YawEpisode>& episodes,
                     std::uint64_t seed) {
  std::vector<io::StampedPose> rows;
  const std::vector<double> times = RowTimes(o.rate_hz, 0.013, duration_s);
  for (std::size_t k = 0; k < times.size(); ++k) {
    const auto g = [&](std::uint64_t c) { return Gaussian(Hash(seed, k, c)); };
    const double t = times[k];
    const Eigen::Isometry3d truth = path.WorldFromBody(t);
    const Eigen::Vector3d p = truth.translation();
    Eigen::Vector3d radial(p.x(), p.y(), 0);
    radial = radial.norm() > 1e-9 ? radial.normalized() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d tangential = Eigen::Vector3d::UnitZ().cross(radial);
    const Eigen::Matrix3d slip = RotZ(EpisodeYawDeg(episodes, o.episode_ramp_s, t) * kDeg);
    io::StampedPose row;
    row.t_ns = Stamp(start_ns, t);
    row.world_from_body.translation() = slip * p + o.radial_noise_m * g(0) * radial +
                                        o.tangential_noise_m * g(1) * tangential +
                                        o.vertical_noise_m * g(2) * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d tilt(o.tilt_noise_deg * g(3) * kDeg, o.tilt_noise_deg * g(4) * kDeg, 0);
    row.world_from_body.linear() =
        slip * RotZ(o.yaw_noise_deg * g(5) * kDeg) * SmallRotation(tilt) * truth.linear();
    rows.push_back(row);
  }
  return io::Trajectory(std::move(rows));
}

io::Trajectory VisualOdometry(const HelixPath& path, std::int64_t start_ns, double duration_s,
                              const VoSourceOptions& o, std::uint64_t seed) {
  std::vector<io::StampedPose> rows;
  const std::vector<double> times = RowTimes(o.rate_hz, 0.007, duration_s);
  if (times.empty()) return {};
  Eigen::Isometry3d estimate = path.WorldFromBody(times.front());
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (k > 0) {
      const auto g = [&](std::uint64_t c) { return Gaussian(Hash(seed, k, c)); };
      const double root_dt = std::sqrt(times[k] - times[k - 1]);
      // The true motion between rows in the body frame, measured with noise.
      Eigen::Isometry3d motion =
          path.WorldFromBody(times[k - 1]).inverse() * path.WorldFromBody(times[k]);
      const double sp = o.position_walk_m_per_sqrt_s * root_dt;
      motion.translation() += sp * Eigen::Vector3d(g(0), g(1), g(2));
      const double st = o.tilt_walk_deg_per_sqrt_s * root_dt * kDeg;
      const double sy = o.yaw_walk_deg_per_sqrt_s * root_dt * kDeg;
      motion.linear() = motion.linear() * SmallRotation({st * g(3), st * g(4), sy * g(5)});
      estimate = estimate * motion;
      estimate.linear() = Eigen::Quaterniond(estimate.linear()).normalized().toRotationMatrix();
    }
    rows.push_back({Stamp(start_ns, times[k]), estimate});
  }
  return io::Trajectory(std::move(rows));
}

io::Trajectory Tags(const HelixPath& path, std::int64_t start_ns, double duration_s,
                    double floor_z_m, const TagSourceOptions& o, std::uint64_t seed) {
  std::vector<io::StampedPose> rows;
  const std::vector<double> times = RowTimes(o.rate_hz, 0.031, duration_s);
  for (std::size_t k = 0; k < times.size(); ++k) {
    const Eigen::Isometry3d truth = path.WorldFromBody(times[k]);
    if (truth.translation().z() - floor_z_m > o.max_height_m) continue;
    const auto g = [&](std::uint64_t c) { return Gaussian(Hash(seed, k, c)); };
    io::StampedPose row;
    row.t_ns = Stamp(start_ns, times[k]);
    row.world_from_body.translation() =
        truth.translation() + o.position_noise_m * Eigen::Vector3d(g(0), g(1), g(2));
    const double s = o.rotation_noise_deg * kDeg;
    row.world_from_body.linear() =
        SmallRotation(s * Eigen::Vector3d(g(3), g(4), g(5))) * truth.linear();
    rows.push_back(row);
  }
  return io::Trajectory(std::move(rows));
}

}  // namespace

std::string PoseSourcesOptions::Check() const {
  for (const double rate : {laser.rate_hz, vo.rate_hz, tags.rate_hz})
    if (!(rate > 0 && rate <= 1000)) return "pose source rates must be in (0, 1000] Hz";
  const LaserSourceOptions& l = laser;
  for (const double v :
       {l.radial_noise_m, l.tangential_noise_m, l.vertical_noise_m, l.yaw_noise_deg,
        l.tilt_noise_deg, l.episode_max_deg, vo.position_walk_m_per_sqrt_s,
        vo.yaw_walk_deg_per_sqrt_s, vo.tilt_walk_deg_per_sqrt_s, tags.position_noise_m,
        tags.rotation_noise_deg}) {
    if (!(v >= 0)) return "pose source noise levels must not be negative";
  }
  if (!(l.episode_min_s > 2 * l.episode_ramp_s && l.episode_max_s >= l.episode_min_s &&
        l.episode_ramp_s > 0))
    return "laser episodes: need 0 < 2 ramp < min length <= max length";
  if (!(l.episode_gap_min_s > 0 && l.episode_gap_max_s >= l.episode_gap_min_s))
    return "laser episode gaps: need 0 < min <= max";
  return {};
}

SimulatedPoseSources SimulatePoseSources(const HelixPath& path, std::int64_t start_ns,
                                         double duration_s, double floor_z_m,
                                         const PoseSourcesOptions& o, std::uint64_t seed) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  SimulatedPoseSources out;
  out.laser_episodes = DrawEpisodes(o.laser, duration_s, Hash(seed, 0xe915));
  out.laser = Laser(path, start_ns, duration_s, o.laser, out.laser_episodes, Hash(seed, 0x1a5e));
  out.vo = VisualOdometry(path, start_ns, duration_s, o.vo, Hash(seed, 0x0d0));
  out.tags = Tags(path, start_ns, duration_s, floor_z_m, o.tags, Hash(seed, 0x7a9));
  return out;
}

void WritePoseSources(const std::string& dir, const SimulatedPoseSources& s,
                      const PoseSourcesOptions& o) {
  io::WriteEurocPoses(dir + "/laser.csv", s.laser);
  io::WriteEurocPoses(dir + "/vo.csv", s.vo);
  io::WriteEurocPoses(dir + "/tags.csv", s.tags);
  nlohmann::json episodes = nlohmann::json::array();
  for (const YawEpisode& e : s.laser_episodes)
    episodes.push_back({{"start_s", e.start_s}, {"end_s", e.end_s}, {"yaw_deg", e.yaw_deg}});
  const LaserSourceOptions& l = o.laser;
  nlohmann::json j;
  j["frame"] =
      "world_from_body (EuRoC pose CSV), world = chimney frame, z up along the axis; "
      "times in the flight's clock (t_s = path time, 0 at the first stereo pair)";
  j["laser"] = {{"file", "laser.csv"},
                {"what",
                 "3D-laser pose tracking against the wall: white noise per row, and yaw "
                 "misregistration episodes (the pose turned about the chimney axis, position "
                 "included) with linear ramps"},
                {"rate_hz", l.rate_hz},
                {"noise",
                 {{"radial_m", l.radial_noise_m},
                  {"tangential_m", l.tangential_noise_m},
                  {"vertical_m", l.vertical_noise_m},
                  {"yaw_deg", l.yaw_noise_deg},
                  {"tilt_deg", l.tilt_noise_deg}}},
                {"episode_ramp_s", l.episode_ramp_s},
                {"episodes", episodes},
                {"rows", s.laser.size()}};
  j["vo"] = {{"file", "vo.csv"},
             {"what",
              "visual odometry: noisy body-frame motions chained from the true start "
              "pose (random walk in position and yaw)"},
             {"rate_hz", o.vo.rate_hz},
             {"noise",
              {{"position_walk_m_per_sqrt_s", o.vo.position_walk_m_per_sqrt_s},
               {"yaw_walk_deg_per_sqrt_s", o.vo.yaw_walk_deg_per_sqrt_s},
               {"tilt_walk_deg_per_sqrt_s", o.vo.tilt_walk_deg_per_sqrt_s}}},
             {"rows", s.vo.size()}};
  j["tags"] = {
      {"file", "tags.csv"},
      {"what",
       "absolute pose from a down-looking AprilTag floor camera; no rows "
       "above max_height_m over the floor"},
      {"rate_hz", o.tags.rate_hz},
      {"noise",
       {{"position_m", o.tags.position_noise_m}, {"rotation_deg", o.tags.rotation_noise_deg}}},
      {"max_height_m", o.tags.max_height_m},
      {"rows", s.tags.size()}};
  io::WriteJsonFile(dir + "/sources.json", j);
}

}  // namespace flue::sim
