#include "reconstruction/fast_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/stopwatch.h"

namespace flue::recon {

std::string FastMapOptions::Check() const {
  if (!(keyframe_translation_m > 0) || !(keyframe_rotation_deg > 0))
    return "keyframe spacing must be positive";
  if (std::string e = features.Check(); !e.empty()) return e;
  if (std::string e = tracks.Check(); !e.empty()) return e;
  if (std::string e = tracking.Check(); !e.empty()) return e;
  return bundle.Check();
}

namespace {

// Keyframes chosen by the pose file's motion; frames without a pose are named and skipped.
std::vector<Keyframe> KeyframesFromPoses(const io::Dataset& flight, const io::StereoRig& rig,
                                         const io::StereoRectification& rect,
                                         const FastMapOptions& o, FastMapSummary& summary) {
  std::vector<Keyframe> keyframes;
  const Eigen::Isometry3d body_from_cam0 = flight.cameras[0].calibration.cam_from_body.inverse();
  const auto& frames0 = flight.cameras[0].frames;
  const auto& frames1 = flight.cameras[1].frames;
  const std::size_t n = flight.stereo_pairs.size();
  std::vector<std::optional<Eigen::Isometry3d>> prior(n);    // world_from_cam0 per pair
  std::vector<std::pair<std::size_t, std::string>> skipped;  // (pair, why), sorted at the end
  for (std::size_t p = 0; p < n; ++p) {
    const io::PoseSample pose = flight.BodyPoseAtFrame(0, flight.stereo_pairs[p].frame0);
    if (pose.status == io::PoseLookup::kOk) {
      prior[p] = pose.world_from_body * body_from_cam0;
    } else {
      skipped.emplace_back(
          p, frames0.PathOf(flight.stereo_pairs[p].frame0) + ": no pose at this time");
    }
  }
  // The first pair from `from` on that has moved far enough from the last keyframe.
  const auto next_candidate = [&](std::size_t from,
                                  const std::optional<Eigen::Isometry3d>& last) -> std::size_t {
    for (std::size_t p = from; p < n; ++p) {
      if (!prior[p]) continue;
      if (!last) return p;
      const Eigen::Isometry3d motion = last->inverse() * *prior[p];
      const double angle = Eigen::AngleAxisd(motion.linear()).angle() * 180 / M_PI;
      if (motion.translation().norm() >= o.keyframe_translation_m ||
          angle >= o.keyframe_rotation_deg)
        return p;
    }
    return n;
  };
  const auto extract = [&](std::size_t p) {
    const io::StereoPair& pair = flight.stereo_pairs[p];
    Keyframe k;
    k.pair = p;
    k.t_ns = frames0.frames()[pair.frame0].t_ns;
    k.world_from_cam0 = *prior[p];
    k.prior_world_from_cam0 = *prior[p];
    k.features = ExtractStereoFeatures(frames0.Load(pair.frame0), frames1.Load(pair.frame1), rig,
                                       rect, o.features);
    return k;
  };
  // A keyframe is kept when it has enough stereo points; the next one is measured from it.
  std::optional<Eigen::Isometry3d> last;
  const auto keep = [&](Keyframe&& k) {
    if (k.features.size() < static_cast<std::size_t>(o.tracks.min_inliers)) {
      skipped.emplace_back(k.pair, frames0.PathOf(flight.stereo_pairs[k.pair].frame0) + ": " +
                                       std::to_string(k.features.size()) +
                                       " stereo points (textureless wall or no overlap with cam1)");
      return false;
    }
    last = k.world_from_cam0;
    const std::size_t p = k.pair;
    keyframes.push_back(std::move(k));
    ReportProgress(o.progress, {"keyframes", p + 1, n});
    return true;
  };
  // Two candidates at a time, one per core: the second chosen as if the first is
  // kept. When the first is not, the second was measured from the wrong keyframe
  // and is chosen again, so the keyframes are those one at a time would give.
  for (std::size_t p = next_candidate(0, last); p < n;) {
    const std::size_t q = next_candidate(p + 1, prior[p]);
    std::future<Keyframe> second;
    if (q < n) second = std::async(std::launch::async, extract, q);
    const bool kept = keep(extract(p));
    if (!kept) {
      if (second.valid()) second.wait();
      p = next_candidate(p + 1, last);
      continue;
    }
    if (second.valid()) keep(second.get());
    p = q < n ? next_candidate(q + 1, last) : n;
  }
  std::stable_sort(skipped.begin(), skipped.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& entry : skipped) summary.skipped.push_back(std::move(entry.second));
  return keyframes;
}

// World velocity of the body at pair p from the tracked poses of its neighbours.
Eigen::Vector3d TrackedVelocity(const StereoInertialTrack& track, std::size_t p) {
  const std::size_t a = p > 0 && track.world_from_body[p - 1] ? p - 1 : p;
  const std::size_t b = p + 1 < track.t_ns.size() && track.world_from_body[p + 1] ? p + 1 : p;
  if (a == b || !track.world_from_body[a] || !track.world_from_body[b])
    return Eigen::Vector3d::Zero();
  return (track.world_from_body[b]->translation() - track.world_from_body[a]->translation()) /
         (1e-9 * static_cast<double>(track.t_ns[b] - track.t_ns[a]));
}

}  // namespace

FastMap BuildFastMap(const io::Dataset& flight, const FastMapOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const std::optional<io::StereoRig> rig = flight.Rig();
  if (!rig) throw InputError(flight.root + ": the flight has no calibrated stereo pair");
  FastMap map{{}, {}, {}, *rig, {}};
  FastMapSummary& summary = map.summary;
  summary.pairs = flight.stereo_pairs.size();
  // Grown to cover both inputs: the edges of the flight's coverage are seen by
  // no other keyframe, so the lens's distorted border gives mesh points there
  // (ExtractStereoFeatures takes its corners from the plain image only).
  io::RectificationOptions rectification;
  rectification.cover_input = true;
  const io::StereoRectification rect = io::RectifyStereo(*rig, rectification);
  const auto& frames0 = flight.cameras[0].frames;
  const auto& frames1 = flight.cameras[1].frames;

  const auto start = std::chrono::steady_clock::now();
  std::optional<BundleImu> imu;
  if (!flight.trajectory.empty()) {
    summary.prior = "poses file " + flight.poses_file;
    map.keyframes = KeyframesFromPoses(flight, *rig, rect, o, summary);
  } else {
    StereoInertialOptions tracking = o.tracking;
    tracking.use_imu = o.use_imu;
    tracking.keyframe_translation_m = o.keyframe_translation_m;
    tracking.keyframe_rotation_deg = o.keyframe_rotation_deg;
    tracking.features = o.features;
    tracking.flow = o.tracks;
    if (!tracking.progress) tracking.progress = o.progress;
    StereoInertialTrack track = TrackStereoInertial(flight, rect, tracking);
    summary.prior = track.summary.prior;
    summary.skipped = track.summary.skipped;
    if (o.use_imu) {
      imu.emplace();
      imu->samples = std::move(track.imu_in_body);
      imu->noise = flight.imu->calibration.noise;
      imu->cam0_from_body = flight.cameras[0].calibration.cam_from_body;
      const auto shift_ns = static_cast<std::int64_t>(
          std::llround(flight.cameras[0].calibration.timeshift_cam_imu_s * 1e9));
      for (const Keyframe& k : track.keyframes) {
        imu->t_imu_ns.push_back(k.t_ns + shift_ns);
        imu->velocity.push_back(TrackedVelocity(track, k.pair));
      }
    }
    map.keyframes = std::move(track.keyframes);
    summary.tracking = std::move(track.summary);
  }
  summary.seconds_features = SecondsSince(start);
  summary.keyframes = map.keyframes.size();
  if (map.keyframes.size() < 2) {
    std::string message = flight.root;
    message += ": fewer than two usable keyframes (";
    message += std::to_string(summary.skipped.size());
    message += " frames skipped";
    if (!summary.skipped.empty()) {
      message += ", e.g. ";
      message += summary.skipped.front();
    }
    message += "); check that the flight moves and the cameras see a textured wall";
    throw InputError(message);
  }

  const auto matching = std::chrono::steady_clock::now();
  TrackOptions track_options = o.tracks;
  if (!track_options.progress) track_options.progress = o.progress;
  const GreyImageSource images = [&](int k, int camera) {
    const io::StereoPair& pair =
        flight.stereo_pairs[map.keyframes[static_cast<std::size_t>(k)].pair];
    return TrackingImage(camera == 0 ? frames0.Load(pair.frame0) : frames1.Load(pair.frame1));
  };
  TrackSet tracks = BuildTracks(map.keyframes, *rig, images, track_options);
  summary.seconds_matching = SecondsSince(matching);
  if (tracks.tracks.empty())
    throw InputError(flight.root + ": no keyframes overlap (no tracks between " +
                     frames0.PathOf(flight.stereo_pairs[map.keyframes.front().pair].frame0) +
                     " and " +
                     frames0.PathOf(flight.stereo_pairs[map.keyframes.back().pair].frame0) + ")");

  const auto bundle = std::chrono::steady_clock::now();
  BundleOptions bundle_options = o.bundle;
  if (!bundle_options.progress) bundle_options.progress = o.progress;
  summary.bundle = AdjustBundle(map.keyframes, tracks, map.rig, map.points, bundle_options,
                                imu ? &*imu : nullptr);
  summary.seconds_bundle = SecondsSince(bundle);
  summary.map_points = map.points.size();
  map.tracks = std::move(tracks.tracks);
  tracks.tracks.clear();
  summary.tracks = std::move(tracks);
  return map;
}

}  // namespace flue::recon
