#include "fusion/pose_source.h"

#include <algorithm>
#include <cmath>

#include "io/error.h"

namespace flue::fusion {

namespace {

std::string Span(const PoseSource& s) {
  char text[96];
  std::snprintf(text, sizeof text, "[%.3f, %.3f] s", s.poses.start_ns() * 1e-9,
                s.poses.end_ns() * 1e-9);
  return text;
}

bool Overlaps(std::int64_t a0, std::int64_t a1, std::int64_t b0, std::int64_t b1) {
  return a0 <= b1 && b0 <= a1;
}

}  // namespace

double RowRateHz(const io::Trajectory& poses) {
  if (poses.size() < 2) return 0;
  return static_cast<double>(poses.size() - 1) / ((poses.end_ns() - poses.start_ns()) * 1e-9);
}

std::optional<Eigen::Isometry3d> SourcePoseAt(const io::Trajectory& poses, std::int64_t t_ns,
                                              std::int64_t max_gap_ns) {
  const io::PoseSample s = poses.At(t_ns, max_gap_ns);
  if (s.status != io::PoseLookup::kOk) return std::nullopt;
  return s.world_from_body;
}

std::int64_t MaxGapNs(const io::Trajectory& poses) {
  if (poses.size() < 2) return 50'000'000;
  std::vector<std::int64_t> periods;
  periods.reserve(poses.size() - 1);
  for (std::size_t i = 1; i < poses.size(); ++i)
    periods.push_back(poses.poses()[i].t_ns - poses.poses()[i - 1].t_ns);
  std::nth_element(periods.begin(), periods.begin() + periods.size() / 2, periods.end());
  return std::max<std::int64_t>(50'000'000, 3 * periods[periods.size() / 2]);
}

double YawRad(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

double WrapAngle(double a) { return std::remainder(a, 2 * M_PI); }

void CheckOverlap(const std::vector<PoseSource>& sources, std::int64_t imu_start_ns,
                  std::int64_t imu_end_ns) {
  for (const PoseSource& s : sources) {
    if (s.poses.empty()) throw InputError(s.file + ": source " + s.name + " holds no poses");
  }
  for (const PoseSource& s : sources) {
    if (imu_end_ns > imu_start_ns &&
        !Overlaps(s.poses.start_ns(), s.poses.end_ns(), imu_start_ns, imu_end_ns)) {
      char imu[96];
      std::snprintf(imu, sizeof imu, "[%.3f, %.3f] s", imu_start_ns * 1e-9, imu_end_ns * 1e-9);
      throw InputError(s.file + ": source " + s.name + " spans " + Span(s) +
                       ", which never overlaps the IMU's " + imu +
                       " (a different clock? give --time-offset " + s.name + "=SECONDS)");
    }
    if (sources.size() < 2) continue;
    const bool any = std::any_of(sources.begin(), sources.end(), [&](const PoseSource& o) {
      return &o != &s &&
             Overlaps(s.poses.start_ns(), s.poses.end_ns(), o.poses.start_ns(), o.poses.end_ns());
    });
    if (!any) {
      throw InputError(s.file + ": source " + s.name + " spans " + Span(s) +
                       ", which never overlaps another source in time (a different clock? give "
                       "--time-offset " +
                       s.name + "=SECONDS)");
    }
  }
}

}  // namespace flue::fusion
