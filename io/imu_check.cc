#include "io/imu_check.h"

#include <algorithm>
#include <cmath>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::io {

namespace {

// Per kind, this many problems are listed row by row; the rest are counted.
constexpr std::size_t kListed = 20;

std::string Ms(double ns) { return FormatDouble(std::round(ns * 1e-5) / 10) + " ms"; }

std::int64_t MedianPeriodNs(const std::vector<ImuSample>& s) {
  std::vector<std::int64_t> periods;
  periods.reserve(s.size());
  for (std::size_t i = 1; i < s.size(); ++i) periods.push_back(s[i].t_ns - s[i - 1].t_ns);
  const auto middle = periods.begin() + static_cast<std::ptrdiff_t>(periods.size() / 2);
  std::nth_element(periods.begin(), middle, periods.end());
  return *middle;
}

void CheckGaps(const ImuStream& imu, const ImuCheckOptions& o, std::int64_t period,
               ImuSummary& summary, Problems& problems) {
  const std::string csv = imu.folder + "/data.csv";
  const auto& s = imu.samples;
  const auto max_gap_ns = static_cast<std::int64_t>(o.max_gap_s * 1e9);
  std::size_t listed = 0;
  for (std::size_t i = 1; i < s.size(); ++i) {
    const std::int64_t gap = s[i].t_ns - s[i - 1].t_ns;
    summary.max_gap_ms = std::max(summary.max_gap_ms, static_cast<double>(gap) * 1e-6);
    if (static_cast<double>(gap) <= o.gap_periods * static_cast<double>(period)) continue;
    const auto missing = std::max<std::int64_t>(
        std::llround(static_cast<double>(gap) / static_cast<double>(period)) - 1, 1);
    ++summary.gaps;
    summary.dropped_samples += static_cast<std::size_t>(missing);
    if (listed++ >= kListed) continue;
    const std::string place = csv + ":" + std::to_string(s[i].line);
    const std::string what = "gap of " + Ms(static_cast<double>(gap)) + " before this row (" +
                             std::to_string(missing) + " sample(s) missing)";
    if (gap > max_gap_ns) {
      problems.Error(place, what + ", longer than " + FormatDouble(o.max_gap_s * 1e3) +
                                " ms: motion across it cannot be integrated");
    } else {
      problems.Warning(place, what);
    }
  }
  if (listed > kListed) {
    problems.Warning(csv, "... and " + std::to_string(listed - kListed) + " more gaps");
  }
}

// A run of rows at the channel's extreme value, long enough to be clipping.
void CheckSaturation(const ImuStream& imu, const ImuCheckOptions& o, ImuSummary& summary,
                     Problems& problems) {
  static constexpr const char* kNames[6] = {"w_RS_S_x", "w_RS_S_y", "w_RS_S_z",
                                            "a_RS_S_x", "a_RS_S_y", "a_RS_S_z"};
  const auto& s = imu.samples;
  const auto value = [&](std::size_t i, int c) {
    return c < 3 ? s[i].gyro_rad_s[c] : s[i].accel_m_s2[c - 3];
  };
  for (int c = 0; c < 6; ++c) {
    double lo = value(0, c), hi = lo;
    for (std::size_t i = 1; i < s.size(); ++i) {
      lo = std::min(lo, value(i, c));
      hi = std::max(hi, value(i, c));
    }
    const double floor = c < 3 ? o.saturation_min_gyro_rad_s : o.saturation_min_accel_m_s2;
    for (const double extreme : {lo, hi}) {
      if (std::abs(extreme) < floor) continue;
      std::size_t runs = 0, first = 0, first_length = 0;
      for (std::size_t i = 0; i < s.size();) {
        std::size_t j = i;
        while (j < s.size() && value(j, c) == extreme) ++j;
        if (j - i >= static_cast<std::size_t>(o.saturation_rows)) {
          if (runs++ == 0) first = i, first_length = j - i;
          summary.saturated_samples += j - i;
        }
        i = j > i ? j : i + 1;
      }
      if (runs == 0) continue;
      problems.Error(imu.folder + "/data.csv:" + std::to_string(s[first].line),
                     std::string(kNames[c]) + " stays at " + FormatDouble(extreme) + " for " +
                         std::to_string(first_length) + " rows, the stream's extreme (" +
                         std::to_string(runs) + " such run(s)): the " +
                         (c < 3 ? "gyroscope" : "accelerometer") + " saturates there");
    }
  }
}

void CheckOverlap(const Dataset& dataset, const ImuStream& imu, ImuSummary& summary,
                  Problems& problems) {
  for (const CameraStream& cam : dataset.cameras) {
    const auto shift =
        static_cast<std::int64_t>(std::llround(cam.calibration.timeshift_cam_imu_s * 1e9));
    std::size_t outside = 0, first = 0;
    const auto& frames = cam.frames.frames();
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const std::int64_t t = frames[i].t_ns + shift;
      if (t >= imu.start_ns() && t <= imu.end_ns()) continue;
      if (outside++ == 0) first = i;
    }
    summary.frames_outside += outside;
    if (outside == 0) continue;
    const std::string span = imu.folder + "/data.csv spans " + std::to_string(imu.start_ns()) +
                             " to " + std::to_string(imu.end_ns()) + " ns";
    const std::string place = cam.folder + "/data.csv:" + std::to_string(frames[first].csv_line);
    if (outside == frames.size()) {
      problems.Error(place, "no frame of " + cam.calibration.name + " lies in the IMU's time (" +
                                span + "; are both clocks the same? see timeshift_cam_imu)");
    } else {
      problems.Warning(place, std::to_string(outside) + " of " + std::to_string(frames.size()) +
                                  " frames of " + cam.calibration.name +
                                  " lie outside the IMU's time, this one first (" + span + ")");
    }
  }
}

}  // namespace

std::string ImuCheckOptions::Check() const {
  if (!(gap_periods > 1)) return "IMU gap threshold must exceed one period";
  if (!(max_gap_s > 0)) return "IMU maximum gap must be positive";
  if (saturation_rows < 2) return "IMU saturation needs at least two rows";
  if (!(rate_tolerance > 0)) return "IMU rate tolerance must be positive";
  return {};
}

ImuSummary CheckImu(const Dataset& dataset, const ImuCheckOptions& options, Problems& problems) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  ImuSummary summary;
  if (!dataset.imu) return summary;
  const ImuStream& imu = *dataset.imu;
  summary.present = true;
  summary.folder = imu.folder;
  summary.samples = imu.samples.size();
  summary.rejected_rows = imu.rejected_rows;
  summary.nominal_rate_hz = imu.calibration.rate_hz;
  summary.noise_known = imu.calibration.known;
  summary.noise = imu.calibration.noise;
  if (imu.samples.size() < 2) return summary;
  summary.duration_s = static_cast<double>(imu.end_ns() - imu.start_ns()) * 1e-9;
  const std::int64_t period = MedianPeriodNs(imu.samples);
  summary.rate_hz = 1e9 / static_cast<double>(period);
  const double nominal = summary.nominal_rate_hz;
  if (nominal > 0 && std::abs(nominal - summary.rate_hz) > options.rate_tolerance * nominal) {
    problems.Warning(imu.folder + "/sensor.yaml",
                     "rate_hz is " + FormatDouble(nominal) + " but samples come at " +
                         FormatDouble(std::round(summary.rate_hz * 100) / 100) + " Hz");
  }
  CheckGaps(imu, options, period, summary, problems);
  CheckSaturation(imu, options, summary, problems);
  CheckOverlap(dataset, imu, summary, problems);
  return summary;
}

}  // namespace flue::io
