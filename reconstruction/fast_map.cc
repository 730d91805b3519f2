#include "reconstruction/fast_map.h"

#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/stopwatch.h"

namespace flue::recon {
namespace {}  // namespace

std::string FastMapOptions::Check() const {
  if (!(keyframe_translation_m > 0) || !(keyframe_rotation_deg > 0))
    return "keyframe spacing must be positive";
  if (std::string e = features.Check(); !e.empty()) return e;
  if (std::string e = tracks.Check(); !e.empty()) return e;
  return bundle.Check();
}

FastMap BuildFastMap(const io::Dataset& flight, const FastMapOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const std::optional<io::StereoRig> rig = flight.Rig();
  if (!rig) throw InputError(flight.root + ": the flight has no calibrated stereo pair");
  if (flight.trajectory.empty())
    throw InputError(flight.root +
                     ": the flight has no poses; fast reconstruction needs the "
                     "onboard estimate as its prior");
  FastMap map{{}, {}, {}, *rig, {}};
  FastMapSummary& summary = map.summary;
  summary.pairs = flight.stereo_pairs.size();
  const io::StereoRectification rect = io::RectifyStereo(*rig, {});
  const Eigen::Isometry3d body_from_cam0 = flight.cameras[0].calibration.cam_from_body.inverse();

  // Keyframes by the prior's motion; frames without a pose are named and skipped.
  const auto start = std::chrono::steady_clock::now();
  const auto& frames0 = flight.cameras[0].frames;
  const auto& frames1 = flight.cameras[1].frames;
  std::optional<Eigen::Isometry3d> last;
  for (std::size_t p = 0; p < flight.stereo_pairs.size(); ++p) {
    const io::StereoPair& pair = flight.stereo_pairs[p];
    const io::PoseSample pose = flight.BodyPoseAtFrame(0, pair.frame0);
    const std::string name = frames0.PathOf(pair.frame0);
    if (pose.status != io::PoseLookup::kOk) {
      summary.skipped.push_back(name + ": no pose at this time");
      continue;
    }
    const Eigen::Isometry3d world_from_cam0 = pose.world_from_body * body_from_cam0;
    if (last) {
      const Eigen::Isometry3d motion = last->inverse() * world_from_cam0;
      const double angle = Eigen::AngleAxisd(motion.linear()).angle() * 180 / M_PI;
      if (motion.translation().norm() < o.keyframe_translation_m && angle < o.keyframe_rotation_deg)
        continue;
    }
    Keyframe k;
    k.pair = p;
    k.t_ns = frames0.frames()[pair.frame0].t_ns;
    k.world_from_cam0 = world_from_cam0;
    k.prior_world_from_cam0 = world_from_cam0;
    k.features = ExtractStereoFeatures(frames0.Load(pair.frame0), frames1.Load(pair.frame1), *rig,
                                       rect, o.features);
    if (k.features.size() < static_cast<std::size_t>(o.tracks.min_inliers)) {
      summary.skipped.push_back(name + ": " + std::to_string(k.features.size()) +
                                " stereo points (textureless wall or no overlap with cam1)");
      continue;
    }
    last = world_from_cam0;
    map.keyframes.push_back(std::move(k));
    ReportProgress(o.progress, {"keyframes", p + 1, flight.stereo_pairs.size()});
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
    cv::Mat grey;
    cv::cvtColor(camera == 0 ? frames0.Load(pair.frame0) : frames1.Load(pair.frame1), grey,
                 cv::COLOR_BGR2GRAY);
    // The LED's fall-off and the vignetting stay put in the image while the wall
    // moves: high-pass the image so Lucas-Kanade follows the wall, not the light.
    cv::Mat grey_f, low;
    grey.convertTo(grey_f, CV_32F);
    cv::GaussianBlur(grey_f, low, cv::Size(), 0.01 * grey.cols);
    cv::Mat high = grey_f - low;
    high.convertTo(grey, CV_8U, 2.0, 128);
    return grey;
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
  summary.bundle = AdjustBundle(map.keyframes, tracks, map.rig, map.points, bundle_options);
  summary.seconds_bundle = SecondsSince(bundle);
  summary.map_points = map.points.size();
  map.tracks = std::move(tracks.tracks);
  tracks.tracks.clear();
  summary.tracks = std::move(tracks);
  return map;
}

}  // namespace flue::recon
