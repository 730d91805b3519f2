#include "reconstruction/stereo_inertial_tracking.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/stopwatch.h"
#include "reconstruction/imu_preintegration.h"

namespace flue::recon {
namespace {

double AngleDeg(const Eigen::Matrix3d& rotation) {
  return Eigen::AngleAxisd(rotation).angle() * 180 / M_PI;
}

// The samples in the body frame (EuRoC's T_BS: body_from_imu). Only the
// rotation is applied: the lever arm's centripetal term is below the
// accelerometer's noise for the few centimetres a rig has.
std::vector<io::ImuSample> SamplesInBody(const io::ImuStream& imu) {
  std::vector<io::ImuSample> out = imu.samples;
  const Eigen::Matrix3d body_from_imu = imu.calibration.body_from_imu.linear();
  for (io::ImuSample& s : out) {
    s.gyro_rad_s = body_from_imu * s.gyro_rad_s;
    s.accel_m_s2 = body_from_imu * s.accel_m_s2;
  }
  return out;
}

// Roll and pitch from the mean specific force over [from_ns, from_ns + window]:
// at rest it is -g in the body, i.e. world z up.
Eigen::Matrix3d WorldFromBodyByGravity(const std::vector<io::ImuSample>& samples,
                                       std::int64_t from_ns, double window_s) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const auto to_ns = from_ns + static_cast<std::int64_t>(window_s * 1e9);
  for (const io::ImuSample& s : samples)
    if (s.t_ns >= from_ns && s.t_ns <= to_ns) sum += s.accel_m_s2;
  if (!(sum.norm() > 0)) return Eigen::Matrix3d::Identity();
  return Eigen::Quaterniond::FromTwoVectors(sum, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Gravity in the tracked world from the whole flight (the accelerometer's mean
// alone is off by the vehicle's own acceleration, ~10 deg on a tight helix):
// summing v_j - v_i = g t_ij + R_i dv_ij (Forster 2017, eq. (33)) over every
// tracked interval leaves g T = v_end - v_start - sum R_i dv_ij, with the two
// end velocities from the tracked positions. nullopt when it is not near 9.81.
std::optional<Eigen::Vector3d> GravityFromFlight(
    const std::vector<io::ImuSample>& samples, const std::vector<std::int64_t>& t_imu_ns,
    const std::vector<std::optional<Eigen::Isometry3d>>& world_from_body) {
  std::vector<std::size_t> tracked;
  for (std::size_t p = 0; p < world_from_body.size(); ++p)
    if (world_from_body[p]) tracked.push_back(p);
  if (tracked.size() < 4) return std::nullopt;
  const auto velocity = [&](std::size_t a, std::size_t b) {
    return Eigen::Vector3d((world_from_body[b]->translation() - world_from_body[a]->translation()) /
                           (1e-9 * static_cast<double>(t_imu_ns[b] - t_imu_ns[a])));
  };
  // The end velocities between the first two and the last two pairs: sum from
  // the middle of the first interval to the middle of the last.
  const std::size_t first = tracked[0], second = tracked[1];
  const std::size_t last = tracked.back(), before = tracked[tracked.size() - 2];
  const std::int64_t from_ns = (t_imu_ns[first] + t_imu_ns[second]) / 2;
  const std::int64_t to_ns = (t_imu_ns[before] + t_imu_ns[last]) / 2;
  Eigen::Vector3d rotated_dv = Eigen::Vector3d::Zero();
  const PreintegrationOptions none;
  for (std::size_t i = 0; i + 1 < tracked.size(); ++i) {
    const std::size_t a = tracked[i], b = tracked[i + 1];
    const std::int64_t start = std::max(from_ns, t_imu_ns[a]), end = std::min(to_ns, t_imu_ns[b]);
    if (end <= start) continue;
    const Eigen::Matrix3d r_a = world_from_body[a]->linear();
    // The rotation at `start` from a's by the gyro.
    const Eigen::Matrix3d r_start =
        start == t_imu_ns[a]
            ? r_a
            : Eigen::Matrix3d(
                  r_a * PreintegrateBetween(samples, t_imu_ns[a], start, none).delta_rotation());
    rotated_dv += r_start * PreintegrateBetween(samples, start, end, none).delta_v();
  }
  const double span_s = 1e-9 * static_cast<double>(to_ns - from_ns);
  if (!(span_s > 0)) return std::nullopt;
  const Eigen::Vector3d g =
      (velocity(before, last) - velocity(first, second) - rotated_dv) / span_s;
  if (std::abs(g.norm() - 9.81) > 0.5) return std::nullopt;
  return g;
}

// The motion prediction of pair p from the last two tracked ones.
struct Predictor {
  const std::vector<io::ImuSample>* samples = nullptr;  // null: no IMU
  Eigen::Isometry3d Predict(const Eigen::Isometry3d& last, std::int64_t last_ns,
                            const std::optional<Eigen::Isometry3d>& previous,
                            std::int64_t previous_ns, std::int64_t now_ns) const {
    Eigen::Isometry3d out = last;
    const double dt = 1e-9 * static_cast<double>(now_ns - last_ns);
    if (previous) {
      const double dt_before = 1e-9 * static_cast<double>(last_ns - previous_ns);
      const Eigen::Vector3d v = (last.translation() - previous->translation()) / dt_before;
      out.translation() = last.translation() + v * dt;
      if (!samples) {
        const Eigen::AngleAxisd turn(previous->linear().transpose() * last.linear());
        out.linear() =
            last.linear() *
            Eigen::AngleAxisd(turn.angle() * dt / dt_before, turn.axis()).toRotationMatrix();
      }
    }
    if (samples)
      out.linear() =
          last.linear() * PreintegrateBetween(*samples, last_ns, now_ns, {}).delta_rotation();
    return out;
  }
};

// The images' dominant shift, pixels (phase correlation at 1/4 size).
Eigen::Vector2d DominantShift(const cv::Mat& image_a, const cv::Mat& image_b) {
  constexpr double kScale = 0.25;
  cv::Mat a, b;
  cv::resize(image_a, a, cv::Size(), kScale, kScale, cv::INTER_AREA);
  cv::resize(image_b, b, cv::Size(), kScale, kScale, cv::INTER_AREA);
  a.convertTo(a, CV_32F);
  b.convertTo(b, CV_32F);
  cv::Mat window;
  cv::createHanningWindow(window, a.size(), CV_32F);
  const cv::Point2d shift = cv::phaseCorrelate(a, b, window) / kScale;
  return {shift.x, shift.y};
}

// A start for b_from_a when the prediction missed: the images' dominant shift
// explained by a sideways translation at the keyframe's median depth after the
// given rotation (the gyro's), or, with no rotation known, by a turn alone.
Eigen::Isometry3d MotionFromShift(const Keyframe& a, const cv::Mat& image_a, const cv::Mat& image_b,
                                  const io::Camera& cam0,
                                  const std::optional<Eigen::Matrix3d>& rotation) {
  const Eigen::Vector2d shift = DominantShift(image_a, image_b);
  const double fx = cam0.intrinsics().fx, fy = cam0.intrinsics().fy;
  Eigen::Isometry3d b_from_a = Eigen::Isometry3d::Identity();
  if (!rotation) {
    // A point on the optical axis lands at fx tan(angle about y), -fy tan(angle about x).
    b_from_a.linear() = (Eigen::AngleAxisd(std::atan(shift.x() / fx), Eigen::Vector3d::UnitY()) *
                         Eigen::AngleAxisd(-std::atan(shift.y() / fy), Eigen::Vector3d::UnitX()))
                            .toRotationMatrix();
    return b_from_a;
  }
  std::vector<double> depths;
  for (const Eigen::Vector3d& p : a.features.point_cam0) depths.push_back(p.z());
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  const double depth = depths.empty() ? 1.0 : depths[depths.size() / 2];
  b_from_a.linear() = *rotation;
  // The optical-axis point at that depth, turned, then moved to land `shift` off the centre.
  const Eigen::Vector3d q = *rotation * Eigen::Vector3d(0, 0, depth);
  b_from_a.translation() =
      Eigen::Vector3d(shift.x() * q.z() / fx - q.x(), shift.y() * q.z() / fy - q.y(), 0);
  return b_from_a;
}

}  // namespace

std::string StereoInertialOptions::Check() const {
  if (!(keyframe_translation_m > 0) || !(keyframe_rotation_deg > 0))
    return "keyframe spacing must be positive";
  if (renew_inliers < 0) return "renew_inliers must not be negative";
  if (!(search_radius > 0 && wide_search_radius >= search_radius))
    return "tracking search radii must be positive, the wide one at least the first";
  if (!(gravity_window_s > 0)) return "gravity window must be positive";
  if (!(max_jump_m > 0 && max_jump_deg > 0)) return "tracking jump limits must be positive";
  if (std::string e = features.Check(); !e.empty()) return e;
  return flow.Check();
}

cv::Mat TrackingImage(const cv::Mat& bgr) {
  cv::Mat grey;
  if (bgr.channels() == 3)
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  else
    grey = bgr;
  cv::Mat grey_f, low;
  grey.convertTo(grey_f, CV_32F);
  cv::GaussianBlur(grey_f, low, cv::Size(), 0.01 * grey.cols);
  cv::Mat high = grey_f - low;
  high.convertTo(grey, CV_8U, 2.0, 128);
  return grey;
}

StereoInertialTrack TrackStereoInertial(const io::Dataset& flight,
                                        const io::StereoRectification& rectification,
                                        const StereoInertialOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const auto start = std::chrono::steady_clock::now();
  const std::optional<io::StereoRig> rig = flight.Rig();
  if (!rig) throw InputError(flight.root + ": the flight has no calibrated stereo pair");
  if (o.use_imu && (!flight.imu || flight.imu->samples.size() < 2))
    throw InputError(flight.root +
                     ": the flight has neither poses nor an IMU (mav0/imu0/data.csv); give a "
                     "pose file (--poses FILE) or track with the stereo pair alone (--no-imu)");
  std::vector<io::ImuSample> samples =
      o.use_imu ? SamplesInBody(*flight.imu) : std::vector<io::ImuSample>();
  const io::CameraCalibration& calibration0 = flight.cameras[0].calibration;
  const Eigen::Isometry3d body_from_cam0 = calibration0.cam_from_body.inverse();
  const auto shift_ns =
      static_cast<std::int64_t>(std::llround(calibration0.timeshift_cam_imu_s * 1e9));
  const auto& frames0 = flight.cameras[0].frames;
  const auto& frames1 = flight.cameras[1].frames;
  const std::size_t n = flight.stereo_pairs.size();

  StereoInertialTrack out;
  StereoInertialSummary& s = out.summary;
  s.prior = o.use_imu ? "imu+stereo tracking" : "stereo tracking (no IMU)";
  s.pairs = n;
  out.world_from_body.resize(n);
  out.t_ns.resize(n);
  std::vector<std::int64_t> t_imu(n);
  for (std::size_t p = 0; p < n; ++p) {
    out.t_ns[p] = frames0.frames()[flight.stereo_pairs[p].frame0].t_ns;
    t_imu[p] = out.t_ns[p] + shift_ns;
  }
  if (o.use_imu && n > 0 &&
      (samples.front().t_ns > t_imu.front() || samples.back().t_ns < t_imu.back()))
    throw InputError(
        flight.root + "/mav0/imu0/data.csv: the IMU (" + std::to_string(samples.front().t_ns) +
        " to " + std::to_string(samples.back().t_ns) + " ns) does not cover the frames (" +
        std::to_string(t_imu.front()) + " to " + std::to_string(t_imu.back()) + " ns, IMU clock)");
  const Predictor predictor{o.use_imu ? &samples : nullptr};
  const double radius_px = o.search_radius * rig->cam0.width();
  const double wide_radius_px = o.wide_search_radius * rig->cam0.width();

  // The current keyframe and its tracking image; the last two tracked pairs (cam0).
  std::optional<std::size_t> keyframe;
  cv::Mat keyframe_image;
  std::optional<Eigen::Isometry3d> last, previous;
  std::int64_t last_ns = 0, previous_ns = 0;
  std::size_t inlier_sum = 0;
  for (std::size_t p = 0; p < n; ++p) {
    ReportProgress(o.progress, {"tracking", p, n});
    const io::StereoPair& pair = flight.stereo_pairs[p];
    const cv::Mat image0 = frames0.Load(pair.frame0);
    const cv::Mat image = TrackingImage(image0);
    Eigen::Isometry3d world_from_cam0 = Eigen::Isometry3d::Identity();
    bool renew = !keyframe;
    if (!last) {
      Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
      if (o.use_imu)
        world_from_body.linear() = WorldFromBodyByGravity(samples, t_imu[p], o.gravity_window_s);
      world_from_cam0 = world_from_body * body_from_cam0;
    } else {
      const Eigen::Isometry3d cam0_from_body = body_from_cam0.inverse();
      const std::optional<Eigen::Isometry3d> previous_body =
          previous ? std::optional<Eigen::Isometry3d>(*previous * cam0_from_body) : std::nullopt;
      const Eigen::Isometry3d predicted =
          predictor.Predict(*last * cam0_from_body, last_ns, previous_body, previous_ns, t_imu[p]) *
          body_from_cam0;
      std::optional<PairResult> m;
      if (keyframe) {
        const Keyframe& k = out.keyframes[*keyframe];
        // A match counts when PnP lands near where its flow started: on repetitive
        // masonry a few aliased points can agree on a far-off pose.
        const auto attempt = [&](const Eigen::Isometry3d& start_b_from_a, double radius) {
          PairResult r = MatchIntoImage(k, start_b_from_a, keyframe_image, image, rig->cam0, radius,
                                        o.flow.min_inliers, o.flow);
          const Eigen::Isometry3d jump = start_b_from_a.inverse() * r.b_from_a;
          if (jump.translation().norm() > o.max_jump_m || AngleDeg(jump.linear()) > o.max_jump_deg)
            r.found.clear();
          return r;
        };
        // Started from the images' dominant shift (and the gyro's turn) where the
        // prediction knows no velocity yet (the first pairs: on brick, a start a
        // brick off locks onto the next brick, as consistent for PnP as the right
        // one), or missed (a jolt), in the wider radius.
        const auto from_shift = [&] {
          const Eigen::Matrix3d gyro = (predicted.inverse() * k.world_from_cam0).linear();
          return attempt(
              MotionFromShift(k, keyframe_image, image, rig->cam0,
                              o.use_imu ? std::optional<Eigen::Matrix3d>(gyro) : std::nullopt),
              wide_radius_px);
        };
        m = previous ? attempt(predicted.inverse() * k.world_from_cam0, radius_px) : from_shift();
        // Whichever was not tried first, as the fallback.
        if (m->found.empty())
          m = previous ? from_shift()
                       : attempt(predicted.inverse() * k.world_from_cam0, wide_radius_px);
      }
      if (!m || m->found.empty()) {
        world_from_cam0 = predicted;
        s.lost.push_back(frames0.PathOf(pair.frame0) + ": not tracked, the prediction kept");
        renew = true;
      } else {
        const Keyframe& k = out.keyframes[*keyframe];
        world_from_cam0 = k.world_from_cam0 * m->b_from_a.inverse();
        ++s.tracked;
        inlier_sum += m->found.size();
        const Eigen::Isometry3d motion = k.world_from_cam0.inverse() * world_from_cam0;
        renew = motion.translation().norm() >= o.keyframe_translation_m ||
                AngleDeg(motion.linear()) >= o.keyframe_rotation_deg ||
                static_cast<int>(m->found.size()) < o.renew_inliers;
      }
    }
    previous = last;
    previous_ns = last_ns;
    last = world_from_cam0;
    last_ns = t_imu[p];
    out.world_from_body[p] = world_from_cam0 * body_from_cam0.inverse();
    if (!renew) continue;
    Keyframe k;
    k.pair = p;
    k.t_ns = out.t_ns[p];
    k.world_from_cam0 = k.prior_world_from_cam0 = world_from_cam0;
    k.features =
        ExtractStereoFeatures(image0, frames1.Load(pair.frame1), *rig, rectification, o.features);
    if (k.features.size() < static_cast<std::size_t>(o.flow.min_inliers)) {
      s.skipped.push_back(frames0.PathOf(pair.frame0) + ": " + std::to_string(k.features.size()) +
                          " stereo points (textureless wall or no overlap with cam1)");
      continue;
    }
    keyframe = out.keyframes.size();
    keyframe_image = image;
    out.keyframes.push_back(std::move(k));
  }
  s.mean_inliers = s.tracked ? static_cast<double>(inlier_sum) / static_cast<double>(s.tracked) : 0;

  // Gravity refined over the whole flight, and the world turned to put it along -z.
  if (o.use_imu)
    if (const auto g = GravityFromFlight(samples, t_imu, out.world_from_body)) {
      Eigen::Isometry3d level = Eigen::Isometry3d::Identity();
      level.linear() =
          Eigen::Quaterniond::FromTwoVectors(-*g, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      for (auto& pose : out.world_from_body)
        if (pose) pose = level * *pose;
      for (Keyframe& k : out.keyframes)
        k.world_from_cam0 = k.prior_world_from_cam0 = level * k.world_from_cam0;
    }
  s.seconds = SecondsSince(start);
  ReportProgress(o.progress, {"tracking", n, n});
  out.imu_in_body = std::move(samples);
  return out;
}

}  // namespace flue::recon
