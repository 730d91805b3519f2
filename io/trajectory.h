#pragma once

// A trajectory of timestamped poses world_from_body, interpolated linearly in
// translation and by SLERP in rotation. It never extrapolates: a time before the
// first pose, after the last or inside a gap longer than the caller's limit is
// reported, not guessed.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

namespace flue::io {

struct StampedPose {
  std::int64_t t_ns = 0;
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
};

enum class PoseLookup { kOk, kEmpty, kBeforeStart, kAfterEnd, kInGap };
const char* ToString(PoseLookup lookup);

struct PoseSample {
  PoseLookup status = PoseLookup::kEmpty;
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();  // valid when kOk
  std::int64_t gap_ns = 0;  // length of the gap around the query time (kInGap)
};

struct PoseGap {
  std::int64_t from_ns = 0;
  std::int64_t to_ns = 0;
};

class Trajectory {
 public:
  Trajectory() = default;
  // Throws flue::InputError when times are not strictly increasing or a pose is
  // not finite.
  explicit Trajectory(std::vector<StampedPose> poses);

  const std::vector<StampedPose>& poses() const { return poses_; }
  bool empty() const { return poses_.empty(); }
  std::size_t size() const { return poses_.size(); }
  std::int64_t start_ns() const { return poses_.empty() ? 0 : poses_.front().t_ns; }
  std::int64_t end_ns() const { return poses_.empty() ? 0 : poses_.back().t_ns; }

  // Pose at t_ns. Neighbouring poses further apart than max_gap_ns give kInGap.
  PoseSample At(std::int64_t t_ns, std::int64_t max_gap_ns) const;
  // Intervals between consecutive poses longer than max_gap_ns.
  std::vector<PoseGap> Gaps(std::int64_t max_gap_ns) const;

 private:
  std::vector<StampedPose> poses_;
};

// Interpolates between two poses; alpha in [0, 1].
Eigen::Isometry3d Interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double alpha);

}  // namespace flue::io
