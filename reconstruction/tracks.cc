#include "reconstruction/tracks.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/video/tracking.hpp>

#include "io/error.h"

namespace flue::recon {
namespace {

// Decoded keyframe images, the most recent few kept.
class ImageCache {
 public:
  ImageCache(const GreyImageSource& source, std::size_t capacity)
      : source_(source), capacity_(capacity) {}
  // Makes sure the images of `keys` (2 k + camera) are held, decoding the missing
  // ones in parallel; evicts the oldest keyframes' images that are not wanted.
  void Hold(const std::vector<int>& keys) {
    std::vector<int> missing;
    for (const int key : keys)
      if (!images_.count(key) && std::find(missing.begin(), missing.end(), key) == missing.end())
        missing.push_back(key);
    for (auto it = images_.begin();
         it != images_.end() && images_.size() + missing.size() > capacity_;) {
      it = std::find(keys.begin(), keys.end(), it->first) == keys.end() ? images_.erase(it)
                                                                        : std::next(it);
    }
    std::vector<cv::Mat> loaded(missing.size());
    cv::parallel_for_(cv::Range(0, static_cast<int>(missing.size())), [&](const cv::Range& r) {
      for (int i = r.start; i < r.end; ++i) {
        const int key = missing[static_cast<std::size_t>(i)];
        loaded[static_cast<std::size_t>(i)] = source_(key / 2, key % 2);
      }
    });
    for (std::size_t i = 0; i < missing.size(); ++i) images_.emplace(missing[i], loaded[i]);
  }
  // An image Hold() was given; safe to call from several threads at once.
  const cv::Mat& At(int k, int camera) const { return images_.at(2 * k + camera); }

 private:
  const GreyImageSource& source_;
  std::size_t capacity_;
  std::map<int, cv::Mat> images_;
};

// Lucas-Kanade from `from` in `image_a`, started at `predicted` in `image_b`.
// A point is found when its flow runs back to within max_back_error_px of where
// it started and ends within `radius_px` of its prediction; nullopt otherwise.
std::vector<std::optional<Eigen::Vector2d>> FlowNearPrediction(
    const cv::Mat& image_a, const cv::Mat& image_b, const std::vector<cv::Point2f>& from,
    const std::vector<cv::Point2f>& predicted, double radius_px, const TrackOptions& o) {
  std::vector<std::optional<Eigen::Vector2d>> found(from.size());
  if (from.empty()) return found;
  std::vector<cv::Point2f> to = predicted, back = from;
  std::vector<uchar> ok, back_ok;
  std::vector<float> error;
  const cv::Size window(o.window_px, o.window_px);
  const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  cv::calcOpticalFlowPyrLK(image_a, image_b, from, to, ok, error, window, o.pyramid_levels, stop,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  cv::calcOpticalFlowPyrLK(image_b, image_a, to, back, back_ok, error, window, o.pyramid_levels,
                           stop, cv::OPTFLOW_USE_INITIAL_FLOW);
  for (std::size_t m = 0; m < from.size(); ++m) {
    if (!ok[m] || !back_ok[m] || cv::norm(back[m] - from[m]) > o.max_back_error_px) continue;
    if (cv::norm(to[m] - predicted[m]) > radius_px) continue;
    found[m] = Eigen::Vector2d(to[m].x, to[m].y);
  }
  return found;
}

}  // namespace

PairResult MatchIntoImage(const Keyframe& a, const Eigen::Isometry3d& prior_b_from_a,
                          const cv::Mat& image_a, const cv::Mat& image_b, const io::Camera& cam0,
                          double radius_px, int min_inliers, const TrackOptions& o) {
  PairResult out;
  std::vector<int> feature;
  std::vector<cv::Point2f> from, to;
  for (std::size_t i = 0; i < a.features.size(); ++i) {
    const Eigen::Vector3d q = prior_b_from_a * a.features.point_cam0[i];
    const auto predicted = q.z() > 0 ? cam0.Project(q) : std::nullopt;
    if (!predicted || !cam0.Contains(*predicted)) continue;
    feature.push_back(static_cast<int>(i));
    from.emplace_back(static_cast<float>(a.features.pixel0[i].x()),
                      static_cast<float>(a.features.pixel0[i].y()));
    to.emplace_back(static_cast<float>(predicted->x()), static_cast<float>(predicted->y()));
  }
  if (static_cast<int>(feature.size()) < o.min_inliers) return out;
  const std::vector<std::optional<Eigen::Vector2d>> flow =
      FlowNearPrediction(image_a, image_b, from, to, radius_px, o);
  // Stereo points of a (cam0 frame) against normalised rays of b's pixels.
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  std::vector<std::pair<int, Eigen::Vector2d>> candidates;
  for (std::size_t m = 0; m < feature.size(); ++m) {
    if (!flow[m] || !cam0.Contains(*flow[m])) continue;
    const Eigen::Vector2d& pixel = *flow[m];
    const Eigen::Vector3d ray = cam0.Unproject(pixel);
    const Eigen::Vector3d& p = a.features.point_cam0[static_cast<std::size_t>(feature[m])];
    object.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z()));
    image.emplace_back(static_cast<float>(ray.x()), static_cast<float>(ray.y()));
    candidates.emplace_back(feature[m], pixel);
  }
  out.candidates = static_cast<int>(candidates.size());
  if (out.candidates < o.min_inliers) return out;
  // PnP RANSAC in normalised coordinates, the prior motion as the start.
  cv::Mat rvec, tvec;
  const Eigen::Matrix3d r_prior = prior_b_from_a.linear();
  cv::Mat r_cv;
  cv::eigen2cv(r_prior, r_cv);
  cv::Rodrigues(r_cv, rvec);
  cv::eigen2cv(Eigen::Vector3d(prior_b_from_a.translation()), tvec);
  std::vector<int> inliers;
  const double focal = cam0.intrinsics().fx;
  const bool solved = cv::solvePnPRansac(object, image, cv::Mat::eye(3, 3, CV_64F), cv::noArray(),
                                         rvec, tvec, true, o.ransac_iterations, o.inlier_px / focal,
                                         0.999, inliers, cv::SOLVEPNP_ITERATIVE);
  if (!solved || static_cast<int>(inliers.size()) < min_inliers ||
      static_cast<double>(inliers.size()) < o.min_inlier_fraction * out.candidates)
    return out;
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  cv::cv2eigen(r, rotation);
  cv::cv2eigen(tvec, translation);
  out.b_from_a.linear() = rotation;
  out.b_from_a.translation() = translation;
  for (const int i : inliers) out.found.push_back(candidates[static_cast<std::size_t>(i)]);
  return out;
}

namespace {

// The verified matches also found in b's cam1: flow from a's cam0 image started
// where the PnP motion and the rig put each point.
std::vector<std::pair<int, Eigen::Vector2d>> FindInCam1(
    const Keyframe& a, const std::vector<std::pair<int, Eigen::Vector2d>>& found,
    const Eigen::Isometry3d& b_from_a, const cv::Mat& image_a, const cv::Mat& image_b1,
    const io::StereoRig& rig, const TrackOptions& o) {
  std::vector<int> feature;
  std::vector<cv::Point2f> from, to;
  for (const auto& [i, pixel] : found) {
    const Eigen::Vector3d q =
        rig.cam1_from_cam0 * (b_from_a * a.features.point_cam0[static_cast<std::size_t>(i)]);
    const auto predicted = q.z() > 0 ? rig.cam1.Project(q) : std::nullopt;
    if (!predicted || !rig.cam1.Contains(*predicted)) continue;
    feature.push_back(i);
    const Eigen::Vector2d& p0 = a.features.pixel0[static_cast<std::size_t>(i)];
    from.emplace_back(static_cast<float>(p0.x()), static_cast<float>(p0.y()));
    to.emplace_back(static_cast<float>(predicted->x()), static_cast<float>(predicted->y()));
  }
  std::vector<std::pair<int, Eigen::Vector2d>> out;
  const std::vector<std::optional<Eigen::Vector2d>> flow =
      FlowNearPrediction(image_a, image_b1, from, to, o.cam1_max_px, o);
  for (std::size_t m = 0; m < feature.size(); ++m)
    if (flow[m] && rig.cam1.Contains(*flow[m])) out.emplace_back(feature[m], *flow[m]);
  return out;
}

bool LoopCandidate(const Keyframe& a, const Keyframe& b, const TrackOptions& o) {
  const Eigen::Vector3d ca = a.world_from_cam0.translation(), cb = b.world_from_cam0.translation();
  if ((ca - cb).norm() > o.loop_max_distance_m) return false;
  const Eigen::Vector3d za = a.world_from_cam0.linear().col(2);
  const Eigen::Vector3d zb = b.world_from_cam0.linear().col(2);
  return za.dot(zb) >= std::cos(o.loop_max_angle_deg * M_PI / 180);
}

}  // namespace

std::string TrackOptions::Check() const {
  if (neighbours < 1) return "match each keyframe with at least one neighbour";
  if (!(search_radius > 0 && loop_search_radius > 0)) return "search radii must be positive";
  if (window_px < 5 || window_px % 2 == 0) return "Lucas-Kanade window must be odd, >= 5";
  if (pyramid_levels < 0) return "pyramid levels must not be negative";
  if (!(max_back_error_px > 0)) return "forward-backward tolerance must be positive";
  if (!(inlier_px > 0)) return "inlier threshold must be positive";
  if (min_inliers < 6 || loop_min_inliers < 6) return "at least 6 inliers link two keyframes";
  if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1))
    return "inlier fraction must be in [0, 1]";
  if (ransac_iterations < 1) return "at least one RANSAC iteration";
  if (loops_per_keyframe < 0) return "loop candidates per keyframe must not be negative";
  if (!(cam1_max_px > 0)) return "cam1 tolerance must be positive";
  return {};
}

TrackSet BuildTracks(const std::vector<Keyframe>& keyframes, const io::StereoRig& rig,
                     const GreyImageSource& images, const TrackOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  TrackSet out;
  const double width = rig.cam0.width();
  const int n = static_cast<int>(keyframes.size());
  // Every stereo point starts a track with its own two observations.
  std::vector<std::vector<Track>> by_keyframe(keyframes.size());
  for (int k = 0; k < n; ++k) {
    const StereoFeatures& f = keyframes[static_cast<std::size_t>(k)].features;
    for (std::size_t i = 0; i < f.size(); ++i)
      by_keyframe[static_cast<std::size_t>(k)].push_back(
          {k, static_cast<int>(i), {{k, 0, f.pixel0[i]}, {k, 1, f.pixel1[i]}}});
  }
  ImageCache cache(images, 2 * static_cast<std::size_t>(o.neighbours + o.loops_per_keyframe) + 8);
  for (int a = 0; a < n; ++a) {
    const Keyframe& ka = keyframes[static_cast<std::size_t>(a)];
    // Neighbours, then the nearest loop candidates later in the flight.
    std::vector<int> targets;
    for (int b = a + 1; b < n && b <= a + o.neighbours; ++b) targets.push_back(b);
    std::vector<std::pair<double, int>> loops;
    for (int b = a + o.neighbours + 1; b < n; ++b)
      if (LoopCandidate(ka, keyframes[static_cast<std::size_t>(b)], o))
        loops.emplace_back((ka.world_from_cam0.translation() -
                            keyframes[static_cast<std::size_t>(b)].world_from_cam0.translation())
                               .norm(),
                           b);
    std::sort(loops.begin(), loops.end());
    for (std::size_t l = 0; l < loops.size() && static_cast<int>(l) < o.loops_per_keyframe; ++l)
      targets.push_back(loops[l].second);
    std::vector<int> keys = {2 * a};
    for (const int b : targets) {
      keys.push_back(2 * b);
      if (o.cam1_observations) keys.push_back(2 * b + 1);
    }
    cache.Hold(keys);
    // The targets are matched in parallel and their results added in order, so
    // the tracks are those one at a time gives.
    struct TargetResult {
      PairResult pair;
      std::vector<std::pair<int, Eigen::Vector2d>> in_cam1;
    };
    const auto match = [&](std::size_t t) {
      const int b = targets[t];
      const Keyframe& kb = keyframes[static_cast<std::size_t>(b)];
      const bool near = b - a <= o.neighbours;
      TargetResult r;
      r.pair = MatchIntoImage(ka, kb.world_from_cam0.inverse() * ka.world_from_cam0, cache.At(a, 0),
                              cache.At(b, 0), rig.cam0,
                              (near ? o.search_radius : o.loop_search_radius) * width,
                              near ? o.min_inliers : o.loop_min_inliers, o);
      if (o.cam1_observations && !r.pair.found.empty())
        r.in_cam1 =
            FindInCam1(ka, r.pair.found, r.pair.b_from_a, cache.At(a, 0), cache.At(b, 1), rig, o);
      return r;
    };
    std::vector<TargetResult> results(targets.size());
    cv::parallel_for_(cv::Range(0, static_cast<int>(targets.size())), [&](const cv::Range& r) {
      for (int t = r.start; t < r.end; ++t)
        results[static_cast<std::size_t>(t)] = match(static_cast<std::size_t>(t));
    });
    for (std::size_t t = 0; t < targets.size(); ++t) {
      const int b = targets[t];
      const bool near = b - a <= o.neighbours;
      ++out.attempted_pairs;
      out.loop_pairs += near ? 0 : 1;
      const PairResult& m = results[t].pair;
      if (m.found.empty()) continue;
      out.links.push_back(
          {a, b, m.candidates, static_cast<int>(m.found.size()), !near, m.b_from_a});
      for (const auto& [i, pixel] : m.found)
        by_keyframe[static_cast<std::size_t>(a)][static_cast<std::size_t>(i)]
            .observations.push_back({b, 0, pixel});
      for (const auto& [i, pixel] : results[t].in_cam1)
        by_keyframe[static_cast<std::size_t>(a)][static_cast<std::size_t>(i)]
            .observations.push_back({b, 1, pixel});
    }
    ReportProgress(o.progress, {"matching", static_cast<std::size_t>(a + 1), keyframes.size()});
  }
  for (auto& tracks : by_keyframe)
    for (Track& t : tracks)
      if (t.observations.size() > 2) out.tracks.push_back(std::move(t));
  return out;
}

}  // namespace flue::recon
