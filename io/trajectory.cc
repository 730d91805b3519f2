#include "io/trajectory.h"

#include <algorithm>

#include "io/error.h"

namespace flue::io {

const char* ToString(PoseLookup lookup) {
  switch (lookup) {
    case PoseLookup::kOk:
      return "ok";
    case PoseLookup::kEmpty:
      return "no poses";
    case PoseLookup::kBeforeStart:
      return "before the first pose";
    case PoseLookup::kAfterEnd:
      return "after the last pose";
    case PoseLookup::kInGap:
      return "inside a gap between poses";
  }
  return "?";
}

Trajectory::Trajectory(std::vector<StampedPose> poses) : poses_(std::move(poses)) {
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    if (!poses_[i].world_from_body.matrix().allFinite()) {
      throw InputError("trajectory pose " + std::to_string(i) +
                       " at t=" + std::to_string(poses_[i].t_ns) + " ns is not finite");
    }
    if (i > 0 && poses_[i].t_ns <= poses_[i - 1].t_ns) {
      throw InputError("trajectory timestamp " + std::to_string(poses_[i].t_ns) +
                       " is not after the previous one (" + std::to_string(poses_[i - 1].t_ns) +
                       ")");
    }
  }
}

Eigen::Isometry3d Interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                              double alpha) {
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = qa.slerp(alpha, qb).normalized().toRotationMatrix();
  out.translation() = (1 - alpha) * a.translation() + alpha * b.translation();
  return out;
}

PoseSample Trajectory::At(std::int64_t t_ns, std::int64_t max_gap_ns) const {
  PoseSample sample;
  if (poses_.empty()) return sample;
  if (t_ns < poses_.front().t_ns) {
    sample.status = PoseLookup::kBeforeStart;
    return sample;
  }
  if (t_ns > poses_.back().t_ns) {
    sample.status = PoseLookup::kAfterEnd;
    return sample;
  }
  // First pose at or after t_ns.
  const auto it = std::lower_bound(poses_.begin(), poses_.end(), t_ns,
                                   [](const StampedPose& p, std::int64_t t) { return p.t_ns < t; });
  if (it->t_ns == t_ns) {
    sample.status = PoseLookup::kOk;
    sample.world_from_body = it->world_from_body;
    return sample;
  }
  const StampedPose& before = *(it - 1);
  const StampedPose& after = *it;
  const std::int64_t gap = after.t_ns - before.t_ns;
  if (gap > max_gap_ns) {
    sample.status = PoseLookup::kInGap;
    sample.gap_ns = gap;
    return sample;
  }
  const double alpha = static_cast<double>(t_ns - before.t_ns) / static_cast<double>(gap);
  sample.status = PoseLookup::kOk;
  sample.world_from_body = Interpolate(before.world_from_body, after.world_from_body, alpha);
  return sample;
}

std::vector<PoseGap> Trajectory::Gaps(std::int64_t max_gap_ns) const {
  std::vector<PoseGap> gaps;
  for (std::size_t i = 1; i < poses_.size(); ++i) {
    if (poses_[i].t_ns - poses_[i - 1].t_ns > max_gap_ns) {
      gaps.push_back({poses_[i - 1].t_ns, poses_[i].t_ns});
    }
  }
  return gaps;
}

}  // namespace flue::io
