#include "pipeline/fuse_job.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "fusion/plot.h"
#include "io/error.h"
#include "io/imu.h"
#include "io/json_file.h"
#include "io/pose_file.h"
#include "io/stopwatch.h"

namespace flue::pipeline {

namespace fs = std::filesystem;

namespace {

// A gap is an interval longer than this many nominal periods.
constexpr double kGapPeriods = 2.5;

// The rows on the IMU's clock and in the body frame.
io::Trajectory ToBody(const io::Trajectory& t, const FuseSourceSpec& spec) {
  const auto shift = static_cast<std::int64_t>(std::llround(spec.time_offset_s * 1e9));
  const Eigen::Isometry3d sensor_from_body = spec.body_from_sensor.inverse();
  std::vector<io::StampedPose> poses = t.poses();
  for (io::StampedPose& p : poses) {
    p.t_ns += shift;
    p.world_from_body = p.world_from_body * sensor_from_body;
  }
  return io::Trajectory(std::move(poses));
}

// data.csv and sensor.yaml, strictly: a bad row, no noise densities, a T_BS other
// than identity, or a gap is an error naming the file and row.
io::ImuStream ReadImu(const std::string& dir, double* rate_hz) {
  const std::string csv = (fs::path(dir) / "data.csv").string();
  const std::string yaml = (fs::path(dir) / "sensor.yaml").string();
  if (!fs::exists(csv)) throw InputError(csv + ": no IMU data (give the imu0 folder to --imu)");
  if (!fs::exists(yaml)) {
    throw InputError(yaml +
                     ": missing; the fusion needs the IMU's noise densities and random "
                     "walks from it");
  }
  io::ImuCsvContents rows = io::ReadImuCsvTolerant(csv, csv);
  rows.problems.ThrowIfErrors(csv);
  io::ImuCalibrationContents calibration = io::ReadImuSensorYamlTolerant(yaml, yaml);
  calibration.problems.ThrowIfErrors(yaml);
  const io::ImuCalibration& c = calibration.calibration;
  if (!c.known) throw InputError(yaml + ": incomplete (noise densities and random walks needed)");
  if (!c.body_from_imu.isApprox(Eigen::Isometry3d::Identity(), 1e-9)) {
    throw InputError(yaml +
                     ": T_BS is not the identity; flue fuse takes the IMU as the body "
                     "frame of the sources (transform the sources first)");
  }
  const std::vector<io::ImuSample>& s = rows.samples;
  if (s.size() < 2) throw InputError(csv + ": fewer than two IMU samples");
  double period_s = c.rate_hz > 0 ? 1 / c.rate_hz : 0;
  if (period_s == 0) {
    std::vector<std::int64_t> d;
    for (std::size_t i = 1; i < s.size(); ++i) d.push_back(s[i].t_ns - s[i - 1].t_ns);
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    period_s = d[d.size() / 2] * 1e-9;
  }
  for (std::size_t i = 1; i < s.size(); ++i) {
    const double dt = (s[i].t_ns - s[i - 1].t_ns) * 1e-9;
    if (dt > kGapPeriods * period_s) {
      throw InputError(csv + ":" + std::to_string(s[i].line) + ": a gap of " + std::to_string(dt) +
                       " s after the previous sample (line " + std::to_string(s[i - 1].line) +
                       "; nominal period " + std::to_string(period_s) +
                       " s): the IMU cannot carry the motion "
                       "across it; cut the flight or give no --imu");
    }
  }
  *rate_hz = 1 / period_s;
  io::ImuStream stream;
  stream.folder = dir;
  stream.calibration = c;
  stream.samples = std::move(rows.samples);
  return stream;
}

fusion::FusionInput ReadInputs(const FuseJobOptions& o, FuseJobSummary& summary) {
  fusion::FusionInput input;
  for (const FuseSourceSpec& spec : o.sources) {
    fusion::PoseSource s;
    s.name = spec.name;
    s.file = spec.path;
    s.poses = ToBody(io::ReadPoseFile(spec.path), spec);
    s.position_sigma_m = spec.position_sigma_m;
    s.rotation_sigma_deg = spec.rotation_sigma_deg;
    s.time_offset_s = spec.time_offset_s;
    s.relative = spec.relative;
    s.estimate_time_offset = spec.estimate_time_offset;
    input.sources.push_back(std::move(s));
  }
  if (!o.imu_dir.empty()) {
    io::ImuStream imu = ReadImu(o.imu_dir, &summary.imu_rate_hz);
    input.imu = std::move(imu.samples);
    input.imu_noise = imu.calibration.noise;
    summary.imu_samples = input.imu.size();
  }
  return input;
}

void WritePlot(const FuseJobOptions& o, const fusion::FusionInput& input,
               const fusion::FusionResult& r, const io::Trajectory* truth) {
  static constexpr std::array<std::array<std::uint8_t, 3>, 6> kColours{{{40, 40, 220},
                                                                        {220, 120, 30},
                                                                        {40, 170, 40},
                                                                        {180, 60, 180},
                                                                        {30, 170, 220},
                                                                        {120, 120, 0}}};
  std::vector<fusion::PlotSeries> series;
  if (truth != nullptr) series.push_back({"truth", {150, 150, 150}, truth, 3});
  for (std::size_t i = 0; i < input.sources.size(); ++i)
    series.push_back(
        {input.sources[i].name, kColours[i % kColours.size()], &input.sources[i].poses, 1});
  series.push_back({"fused", {0, 0, 0}, &r.fused, 2});
  fusion::PlotOptions plot;
  plot.title = "flue fuse: sources and the fused trajectory (world_from_body)";
  fusion::WriteFusionPlot((fs::path(o.out_dir) / "plot.png").string(), series, truth, plot);
}

}  // namespace

std::string FuseJobOptions::Check() const {
  if (sources.empty()) return "no pose source given";
  if (out_dir.empty()) return "no output folder given";
  std::set<std::string> names;
  for (const FuseSourceSpec& s : sources) {
    if (s.name.empty() || s.path.empty()) return "a source needs a name and a file";
    if (!names.insert(s.name).second)
      return "two sources are named " + s.name + "; name them NAME=FILE";
    if (!(s.position_sigma_m >= 0 && s.rotation_sigma_deg >= 0))
      return "source " + s.name + ": noise must not be negative";
    if (!std::isfinite(s.time_offset_s) || std::abs(s.time_offset_s) > 1e6)
      return "source " + s.name + ": time offset must be finite (seconds)";
    if (s.estimate_time_offset && (imu_dir.empty() || s.relative))
      return "source " + s.name +
             ": a time offset is estimated only for an absolute source "
             "with --imu";
  }
  return fusion.Check();
}

FuseJobSummary RunFuse(const FuseJobOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const auto started = SteadyClock::now();
  FuseJobSummary summary;
  ReportProgress(o.progress, {"reading", 0, 1});
  const fusion::FusionInput input = ReadInputs(o, summary);
  const io::Trajectory truth =
      o.truth_path.empty() ? io::Trajectory() : io::ReadPoseFile(o.truth_path);
  ReportProgress(o.progress, {"reading", 1, 1});
  fusion::FusionOptions fusion_options = o.fusion;
  fusion_options.progress = o.progress;
  summary.result = fusion::Fuse(input, fusion_options);
  const fusion::FusionResult& r = summary.result;
  if (!truth.empty()) {
    const auto add = [&](const std::string& method, const io::Trajectory& t) {
      if (t.size() >= 3) summary.accuracy.push_back({method, fusion::CompareWithTruth(t, truth)});
    };
    add("fused", r.fused);
    add("kalman", r.kalman);
    add("average", r.average);
    for (const fusion::PoseSource& s : input.sources) add(s.name, s.poses);
  }
  ReportProgress(o.progress, {"writing", 0, 1});
  std::error_code ec;
  fs::create_directories(fs::path(o.out_dir) / "baselines", ec);
  if (ec) throw IoError(o.out_dir + ": cannot create: " + ec.message());
  const fs::path out(o.out_dir);
  io::WriteEurocPoses((out / "fused.csv").string(), r.fused);
  io::WriteTumPoses((out / "fused.tum").string(), r.fused);
  if (!r.kalman.empty()) io::WriteTumPoses((out / "baselines" / "kalman.tum").string(), r.kalman);
  if (!r.average.empty())
    io::WriteTumPoses((out / "baselines" / "average.tum").string(), r.average);
  WritePlot(o, input, r, truth.empty() ? nullptr : &truth);
  summary.seconds_total = SecondsSince(started);
  io::WriteJsonFile((out / "report.json").string(), ToJson(o, summary));
  ReportProgress(o.progress, {"writing", 1, 1});
  return summary;
}

}  // namespace flue::pipeline
