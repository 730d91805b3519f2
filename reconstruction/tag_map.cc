#include "reconstruction/tag_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/solver.h>

#include "io/error.h"
#include "io/tag_corners.h"
#include "reconstruction/tag_pose.h"

namespace flue::recon {

namespace {

// Bundle adjustment: one corner of a tag (map_from_tag: angle-axis, translation) in a
// keyframe (cam_from_map: angle-axis, translation).
struct CornerCost {
  Eigen::Vector3d corner_in_tag;
  Eigen::Vector2d pixel;
  const io::Camera* camera;
  template <typename T>
  bool operator()(const T* map_from_tag, const T* cam_from_map, T* r) const {
    const T c[3] = {T(corner_in_tag.x()), T(corner_in_tag.y()), T(corner_in_tag.z())};
    T p_map[3], p_cam[3];
    ceres::AngleAxisRotatePoint(map_from_tag, c, p_map);
    for (int i = 0; i < 3; ++i) p_map[i] += map_from_tag[3 + i];
    ceres::AngleAxisRotatePoint(cam_from_map, p_map, p_cam);
    for (int i = 0; i < 3; ++i) p_cam[i] += cam_from_map[3 + i];
    return TagPixelResidual(*camera, p_cam, pixel, r);
  }
};

void ToParams(const Eigen::Isometry3d& pose, double* v) {
  const Eigen::AngleAxisd aa(pose.linear());
  const Eigen::Vector3d r = aa.angle() * aa.axis();
  for (int i = 0; i < 3; ++i) {
    v[i] = r[i];
    v[3 + i] = pose.translation()[i];
  }
}

Eigen::Isometry3d FromParams(const double* v) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d r(v[0], v[1], v[2]);
  if (r.norm() > 0) pose.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(v[3], v[4], v[5]);
  return pose;
}

double EdgePx(const TagDetection& d) {
  double sum = 0;
  for (int k = 0; k < 4; ++k) sum += (d.corners[k] - d.corners[(k + 1) % 4]).norm();
  return sum / 4;
}

class Mapper {
 public:
  Mapper(const std::vector<TagFrame>& frames, const io::Camera& camera, const TagMapOptions& o)
      : frames_(frames), camera_(camera), o_(o), cam_from_body_(o.body_from_cam.inverse()) {}

  // map_from_body of a frame from the mapped tags it sees; nullopt when it sees none.
  // `placing`: while the map is built, the origin tag alone may pose a frame whatever
  // its size (the anchor; the adjustment corrects it from later views).
  std::optional<TagPoseFit> Pose(const TagFrame& frame, bool placing = false) const {
    const TagDetection* best = nullptr;
    std::vector<Eigen::Vector3d> points;
    std::vector<Eigen::Vector2d> pixels;
    for (const TagDetection& d : frame.tags) {
      const auto tag = map_from_tag_.find(d.id);
      if (tag == map_from_tag_.end() || EdgePx(d) < o_.min_pose_edge_px) continue;
      if (!best || EdgePx(d) > EdgePx(*best)) best = &d;
      const auto corners = io::TagCornersInTag(o_.tag_size_m);
      for (int k = 0; k < 4; ++k) {
        points.push_back(tag->second * corners[k]);
        pixels.push_back(d.corners[k]);
      }
    }
    // One small tag alone leaves its tilt, and so the camera's position, ambiguous.
    if (!best) return std::nullopt;
    if (points.size() == 4 && EdgePx(*best) < o_.min_init_edge_px &&
        !(placing && best->id == origin_)) {
      return std::nullopt;
    }
    const auto cam_from_tag = CamFromTag(*best, camera_, o_.tag_size_m);
    if (!cam_from_tag) return std::nullopt;
    const Eigen::Isometry3d initial =
        map_from_tag_.at(best->id) * cam_from_tag->inverse() * o_.body_from_cam;
    return FitBodyPose(points, pixels, camera_, cam_from_body_, initial, o_.outlier_px);
  }

  // Passes over the flight until no new tag is placed.
  void PlaceTags(int origin) {
    origin_ = origin;
    Eigen::Isometry3d origin_pose = Eigen::Isometry3d::Identity();
    origin_pose.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
    map_from_tag_[origin] = origin_pose;
    keyframe_.assign(frames_.size(), false);
    posed_.assign(frames_.size(), false);
    pose_.assign(frames_.size(), Eigen::Isometry3d::Identity());
    for (bool placed = true; placed;) {
      placed = false;
      std::optional<Eigen::Isometry3d> last_keyframe;
      for (std::size_t f = 0; f < frames_.size(); ++f) {
        const auto fit = Pose(frames_[f], true);
        if (!fit) continue;
        posed_[f] = true;
        pose_[f] = fit->map_from_body;
        const Eigen::Isometry3d map_from_cam = fit->map_from_body * o_.body_from_cam;
        for (const TagDetection& d : frames_[f].tags) {
          if (map_from_tag_.count(d.id) || EdgePx(d) < o_.min_init_edge_px) continue;
          const auto cam_from_tag = CamFromTag(d, camera_, o_.tag_size_m);
          if (!cam_from_tag) continue;
          map_from_tag_[d.id] = map_from_cam * *cam_from_tag;
          keyframe_[f] = placed = true;
        }
        if (last_keyframe) {
          const Eigen::Isometry3d moved = last_keyframe->inverse() * pose_[f];
          const double angle_deg = Eigen::AngleAxisd(moved.linear()).angle() * 180 / M_PI;
          if (moved.translation().norm() > o_.keyframe_translation_m ||
              angle_deg > o_.keyframe_rotation_deg) {
            keyframe_[f] = true;
          }
        } else {
          keyframe_[f] = true;
        }
        if (keyframe_[f]) last_keyframe = pose_[f];
      }
      ReportProgress(o_.progress, {"placing tags", map_from_tag_.size(), 0});
    }
    // A tag seen in few keyframes gets the frames that see it as keyframes too.
    std::map<int, int> views;
    for (std::size_t f = 0; f < frames_.size(); ++f) {
      if (!keyframe_[f]) continue;
      for (const TagDetection& d : frames_[f].tags) ++views[d.id];
    }
    for (std::size_t f = 0; f < frames_.size(); ++f) {
      if (!posed_[f] || keyframe_[f]) continue;
      for (const TagDetection& d : frames_[f].tags) {
        if (map_from_tag_.count(d.id) && views[d.id] < o_.min_keyframe_views) {
          keyframe_[f] = true;
          for (const TagDetection& e : frames_[f].tags) ++views[e.id];
          break;
        }
      }
    }
  }

  // Each tag but the origin fitted again against every posed frame that sees it, from
  // both IPPE solutions of its largest view (the one that explains all views wins): a
  // tag placed from one head-on view may have its tilt flipped.
  void ReplaceTags(int origin) {
    const auto corners = io::TagCornersInTag(o_.tag_size_m);
    for (auto& [id, map_from_tag] : map_from_tag_) {
      if (id == origin) continue;
      std::vector<std::pair<std::size_t, const TagDetection*>> views;
      const TagDetection* best = nullptr;
      std::size_t best_frame = 0;
      for (std::size_t f = 0; f < frames_.size(); ++f) {
        if (!posed_[f]) continue;
        for (const TagDetection& d : frames_[f].tags) {
          if (d.id != id) continue;
          views.emplace_back(f, &d);
          if (!best || EdgePx(d) > EdgePx(*best)) {
            best = &d;
            best_frame = f;
          }
        }
      }
      if (views.size() < 2) continue;
      std::vector<std::array<double, 6>> cams(views.size());
      double best_cost = std::numeric_limits<double>::infinity();
      for (const Eigen::Isometry3d& cam_from_tag :
           CamFromTagCandidates(*best, camera_, o_.tag_size_m)) {
        std::array<double, 6> tag{};
        ToParams(pose_[best_frame] * o_.body_from_cam * cam_from_tag, tag.data());
        ceres::Problem problem;
        for (std::size_t v = 0; v < views.size(); ++v) {
          ToParams((pose_[views[v].first] * o_.body_from_cam).inverse(), cams[v].data());
          for (int k = 0; k < 4; ++k) {
            problem.AddResidualBlock(
                new ceres::AutoDiffCostFunction<CornerCost, 2, 6, 6>(
                    new CornerCost{corners[k], views[v].second->corners[k], &camera_}),
                new ceres::HuberLoss(o_.huber_px), tag.data(), cams[v].data());
          }
          problem.SetParameterBlockConstant(cams[v].data());
        }
        ceres::Solver::Options options;
        options.linear_solver_type = ceres::DENSE_QR;
        options.max_num_iterations = 50;
        ceres::Solver::Summary summary;
        ceres::Solve(options, &problem, &summary);
        if (summary.final_cost < best_cost) {
          best_cost = summary.final_cost;
          map_from_tag = FromParams(tag.data());
        }
      }
    }
  }

  // Every tag but the origin and every keyframe's camera over all corner reprojections.
  void Adjust(int origin, TagMapSummary* s) {
    std::map<int, std::array<double, 6>> tags;
    for (const auto& [id, pose] : map_from_tag_) ToParams(pose, tags[id].data());
    std::map<std::size_t, std::array<double, 6>> cams;
    ceres::Problem problem;
    const auto corners = io::TagCornersInTag(o_.tag_size_m);
    for (std::size_t f = 0; f < frames_.size(); ++f) {
      if (!keyframe_[f]) continue;
      for (const TagDetection& d : frames_[f].tags) {
        if (!tags.count(d.id)) continue;
        if (!cams.count(f)) ToParams((pose_[f] * o_.body_from_cam).inverse(), cams[f].data());
        ++s->observations;
        for (int k = 0; k < 4; ++k) {
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CornerCost, 2, 6, 6>(
                                       new CornerCost{corners[k], d.corners[k], &camera_}),
                                   new ceres::HuberLoss(o_.huber_px), tags[d.id].data(),
                                   cams[f].data());
        }
      }
    }
    s->keyframes = static_cast<int>(cams.size());
    if (problem.HasParameterBlock(tags[origin].data()))
      problem.SetParameterBlockConstant(tags[origin].data());
    ceres::Problem::EvaluateOptions plain;
    plain.apply_loss_function = false;
    const auto rms = [&] {
      std::vector<double> r;
      problem.Evaluate(plain, nullptr, &r, nullptr, nullptr);
      double ssr = 0;
      for (const double e : r) ssr += e * e;
      return std::sqrt(ssr / std::max<std::size_t>(1, r.size()));
    };
    s->initial_rms_px = rms();
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::SPARSE_SCHUR;
    options.max_num_iterations = o_.max_iterations;
    options.num_threads = 2;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    s->iterations = static_cast<int>(summary.iterations.size());
    s->solver_report = summary.message;
    s->final_rms_px = rms();
    for (const auto& [id, v] : tags) map_from_tag_[id] = FromParams(v.data());
    ReportProgress(o_.progress, {"bundle adjustment", 1, 1});
  }

  const std::map<int, Eigen::Isometry3d>& tags() const { return map_from_tag_; }

 private:
  const std::vector<TagFrame>& frames_;
  const io::Camera& camera_;
  const TagMapOptions& o_;
  Eigen::Isometry3d cam_from_body_;
  std::map<int, Eigen::Isometry3d> map_from_tag_;
  int origin_ = -1;
  std::vector<bool> keyframe_, posed_;
  std::vector<Eigen::Isometry3d> pose_;
};

std::string IdList(const std::map<int, int>& ids) {
  std::string out;
  for (const auto& [id, n] : ids) out += (out.empty() ? "" : ", ") + std::to_string(id);
  return out;
}

}  // namespace

std::string TagMapOptions::Check() const {
  if (!(tag_size_m > 0 && tag_size_m < 10)) return "tag size must be in (0, 10) m";
  if (origin_tag < -1) return "origin tag must be an id (>= 0) or -1 for the lowest seen";
  if (!(keyframe_translation_m > 0) || !(keyframe_rotation_deg > 0))
    return "keyframe thresholds must be positive";
  if (!(huber_px > 0) || !(outlier_px > 0)) return "Huber and outlier thresholds must be positive";
  if (max_iterations < 1) return "iterations must be at least 1";
  if (min_keyframe_views < 1) return "keyframe views must be at least 1";
  if (min_pose_edge_px < 0) return "pose edge must not be negative";
  return {};
}

TagMap BuildTagMap(const std::vector<TagFrame>& frames, const io::Camera& camera,
                   const TagMapOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  TagMap out;
  TagMapSummary& s = out.summary;
  s.frames = static_cast<int>(frames.size());
  std::map<int, int> seen;  // id -> frames
  for (const TagFrame& f : frames) {
    if (!f.tags.empty()) ++s.frames_with_tags;
    for (const TagDetection& d : f.tags) ++seen[d.id];
  }
  if (seen.empty()) throw InputError("no tag36h11 tag detected in any of the frames");
  s.origin_tag = o.origin_tag >= 0 ? o.origin_tag : seen.begin()->first;
  if (!seen.count(s.origin_tag)) {
    throw InputError("origin tag " + std::to_string(s.origin_tag) +
                     " is never detected; tags seen: " + IdList(seen));
  }
  Mapper mapper(frames, camera, o);
  mapper.PlaceTags(s.origin_tag);
  mapper.ReplaceTags(s.origin_tag);
  mapper.Adjust(s.origin_tag, &s);
  const auto corners = io::TagCornersInTag(o.tag_size_m);
  for (const auto& [id, n] : seen) {
    const auto tag = mapper.tags().find(id);
    if (tag == mapper.tags().end()) {
      s.unplaced_tags.push_back(id);
      continue;
    }
    MappedTag& m = out.tags.emplace_back();
    m.id = id;
    m.map_from_tag = tag->second;
    for (int k = 0; k < 4; ++k) m.corners_in_map[k] = tag->second * corners[k];
    m.observations = n;
  }
  s.tags = static_cast<int>(out.tags.size());
  std::vector<double> rms;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto fit = mapper.Pose(frames[f]);
    ReportProgress(o.progress, {"frame poses", f + 1, frames.size()});
    if (!fit) continue;
    TagFramePose& p = out.poses.emplace_back();
    p.t_ns = frames[f].t_ns;
    p.map_from_body = fit->map_from_body;
    p.covariance = fit->covariance;
    p.rms_px = fit->rms_px;
    for (const TagDetection& d : frames[f].tags) p.tags += mapper.tags().count(d.id) ? 1 : 0;
    rms.push_back(fit->rms_px);
  }
  s.frames_posed = static_cast<int>(out.poses.size());
  if (!rms.empty()) {
    std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
    s.frame_rms_px = rms[rms.size() / 2];
  }
  return out;
}

}  // namespace flue::recon
