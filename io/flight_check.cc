#include "io/flight_check.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <unordered_set>

#include <opencv2/imgcodecs.hpp>

#include "io/image_header.h"
#include "io/rigid.h"
#include "io/stopwatch.h"
#include "io/text_lines.h"

namespace flue::io {

namespace fs = std::filesystem;

namespace {

// Problems are reported per frame up to this count per camera and kind; the rest
// are summed in one line so a wholly broken stream stays readable.
constexpr std::size_t kListedPerKind = 20;

class CappedReporter {
 public:
  CappedReporter(Problems& problems, std::string summary_place)
      : problems_(problems), summary_place_(std::move(summary_place)) {}
  void Add(Severity severity, const std::string& place, const std::string& kind,
           const std::string& message) {
    if (counts_[kind]++ < kListedPerKind) {
      if (severity == Severity::kError) {
        problems_.Error(place, message);
      } else {
        problems_.Warning(place, message);
      }
    }
    severities_[kind] = severity;
  }

  void Flush() {
    for (const auto& [kind, count] : counts_) {
      if (count <= kListedPerKind) continue;
      const std::string message =
          "... and " + std::to_string(count - kListedPerKind) + " more frames: " + kind;
      if (severities_[kind] == Severity::kError) {
        problems_.Error(summary_place_, message);
      } else {
        problems_.Warning(summary_place_, message);
      }
    }
    counts_.clear();
  }

 private:
  Problems& problems_;
  std::string summary_place_;
  std::map<std::string, std::size_t> counts_;
  std::map<std::string, Severity> severities_;
};

std::string FrameHere(const CameraStream& stream, const FrameRecord& frame) {
  return stream.folder + "/data/" + frame.file + " (data.csv:" + std::to_string(frame.csv_line) +
         ")";
}

std::string Size(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

void SummariseTiming(const CameraStream& stream, CameraSummary& summary, Problems& problems) {
  const auto& frames = stream.frames.frames();
  summary.frames = frames.size();
  if (frames.size() < 2) return;
  summary.duration_s = static_cast<double>(frames.back().t_ns - frames.front().t_ns) * 1e-9;
  const std::int64_t period = MedianFramePeriodNs(stream.frames);
  summary.rate_hz = period > 0 ? 1e9 / static_cast<double>(period) : 0;
  CappedReporter report(problems, stream.folder + "/data.csv");
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const std::int64_t gap = frames[i].t_ns - frames[i - 1].t_ns;
    if (period > 0 && gap * 2 > period * 3) {
      const auto missing = static_cast<std::size_t>(
          std::llround(static_cast<double>(gap) / static_cast<double>(period)) - 1);
      summary.dropped_frames += std::max<std::size_t>(missing, 1);
      report.Add(
          Severity::kWarning, stream.folder + "/data.csv:" + std::to_string(frames[i].csv_line),
          "dropped frames",
          "gap of " + FormatDouble(std::round(gap * 1e-6 * 10) / 10) + " ms before this frame (" +
              std::to_string(std::max<std::size_t>(missing, 1)) + " frame(s) dropped at " +
              FormatDouble(std::round(summary.rate_hz * 10) / 10) + " Hz)");
    }
  }
  report.Flush();
  const double yaml_rate = stream.calibration.rate_hz;
  if (yaml_rate > 0 && std::abs(yaml_rate - summary.rate_hz) > 0.05 * yaml_rate) {
    problems.Warning(stream.folder + "/sensor.yaml",
                     "rate_hz is " + FormatDouble(yaml_rate) + " but frames come at " +
                         FormatDouble(std::round(summary.rate_hz * 100) / 100) + " Hz");
  }
}

// Returns, per frame, whether its header passed (a PNG of the calibrated size):
// only those are decoded, so a header of 100000 x 100000 or a zlib bomb is
// never inflated.
std::vector<char> CheckImages(const FlightCheckOptions& options, const CameraStream& stream,
                              CameraSummary& summary, Problems& problems, std::size_t& done,
                              std::size_t total) {
  const auto& frames = stream.frames.frames();
  std::vector<ImageHeaderResult> headers(frames.size());
  std::map<std::pair<int, int>, std::size_t> sizes;
  CappedReporter report(problems, stream.folder + "/data");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    headers[i] = ReadImageHeader(stream.frames.PathOf(i));
    if (headers[i].header) {
      ++sizes[{headers[i].header->width, headers[i].header->height}];
    } else {
      ++summary.bad_images;
      report.Add(Severity::kError, FrameHere(stream, frames[i]), headers[i].error,
                 headers[i].error);
    }
    if (++done % 256 == 0 || done == total)
      ReportProgress(options.progress, {"image headers", done, total});
  }
  const Camera& camera = stream.calibration.camera;
  std::vector<char> decodable(frames.size(), 0);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& h = headers[i].header;
    decodable[i] = h && h->width == camera.width() && h->height == camera.height();
    if (h && !decodable[i]) {
      ++summary.bad_images;
      report.Add(Severity::kError, FrameHere(stream, frames[i]), "size differs from calibration",
                 "image is " + Size(h->width, h->height) + " but the calibration of " +
                     stream.calibration.name + " says " + Size(camera.width(), camera.height()));
    }
  }
  report.Flush();
  if (!sizes.empty()) {
    const auto common = std::max_element(sizes.begin(), sizes.end(),
                                         [](auto& a, auto& b) { return a.second < b.second; });
    summary.image_width = common->first.first;
    summary.image_height = common->first.second;
  }
  return decodable;
}

void DecodeImages(const FlightCheckOptions& options, const CameraStream& stream,
                  const std::vector<char>& decodable, CameraSummary& summary, Problems& problems,
                  std::size_t& done, std::size_t total) {
  CappedReporter report(problems, stream.folder + "/data");
  const auto& frames = stream.frames.frames();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string path = stream.frames.PathOf(i);
    // An image OpenCV refuses (its pixel limit, a broken stream) is this
    // frame's problem, not the check's end.
    std::string error;
    try {
      if (decodable[i] && cv::imread(path, cv::IMREAD_UNCHANGED).empty())
        error = "cannot be decoded (corrupt image data)";
    } catch (const cv::Exception& e) {
      error = "cannot be decoded (OpenCV: " + e.err + ")";
    }
    if (!error.empty()) {
      ++summary.bad_images;
      report.Add(Severity::kError, FrameHere(stream, frames[i]), "cannot be decoded", error);
    }
    if (++done % 16 == 0 || done == total)
      ReportProgress(options.progress, {"decoding images", done, total});
  }
  report.Flush();
}

void CountUnlisted(const CameraStream& stream, CameraSummary& summary, Problems& problems) {
  std::unordered_set<std::string> listed;
  for (const FrameRecord& f : stream.frames.frames()) listed.insert(f.file);
  std::error_code ec;
  std::string example;
  for (const auto& entry : fs::directory_iterator(stream.frames.data_dir(), ec)) {
    const std::string name = entry.path().filename().string();
    std::error_code type_ec;  // a symlink loop is not a file, and not the check's end
    if (entry.is_regular_file(type_ec) && !listed.count(name)) {
      if (summary.unlisted_images++ == 0) example = name;
    }
  }
  if (ec) {
    problems.Error(stream.folder + "/data", "image folder cannot be listed: " + ec.message());
  } else if (summary.unlisted_images > 0) {
    problems.Warning(stream.folder + "/data", std::to_string(summary.unlisted_images) +
                                                  " file(s) not named in data.csv (e.g. " +
                                                  example + ")");
  }
}

void CheckStereo(const Dataset& dataset, FlightReport& report) {
  if (dataset.cameras.size() < 2) {
    report.problems.Warning(".", "fewer than two calibrated cameras: no stereo pairs");
    return;
  }
  report.stereo_pairs = dataset.stereo_pairs.size();
  report.unpaired_frames = dataset.cameras[0].frames.size() + dataset.cameras[1].frames.size() -
                           2 * dataset.stereo_pairs.size();
  double sum = 0;
  for (const StereoPair& pair : dataset.stereo_pairs) {
    const double skew_ms = std::abs(static_cast<double>(pair.skew_ns)) * 1e-6;
    report.max_stereo_skew_ms = std::max(report.max_stereo_skew_ms, skew_ms);
    sum += skew_ms;
  }
  if (!dataset.stereo_pairs.empty()) report.mean_stereo_skew_ms = sum / dataset.stereo_pairs.size();
  if (report.unpaired_frames > 0) {
    report.problems.Warning("mav0", std::to_string(report.unpaired_frames) +
                                        " frame(s) of cam0/cam1 have no partner in the other "
                                        "camera within the stereo tolerance");
  }
}

void CheckRig(const Dataset& dataset, FlightReport& report) {
  if (dataset.cameras.size() < 2) return;
  const auto rig = dataset.Rig();
  if (!rig) {
    report.problems.Error(dataset.calibration_file,
                          "the pose of cam1 relative to cam0 is unknown (no T_cn_cnm1, "
                          "no T_cam_imu for both)");
    return;
  }
  report.baseline_m = rig->BaselineM();
  if (report.baseline_m < 0.01 || report.baseline_m > 2.0) {
    report.problems.Warning(dataset.calibration_file,
                            "stereo baseline " + FormatDouble(report.baseline_m) +
                                " m is implausible for a drone rig (expected 0.01-2 m; "
                                "translations must be in metres)");
  }
  const auto& c0 = dataset.cameras[0].calibration;
  const auto& c1 = dataset.cameras[1].calibration;
  if (c1.cam_from_previous && c0.has_cam_from_body && c1.has_cam_from_body) {
    const Eigen::Isometry3d via_imu = c1.cam_from_body * c0.cam_from_body.inverse();
    const double dt = TranslationDifferenceM(via_imu, *c1.cam_from_previous);
    const double dr = RotationDifferenceDeg(via_imu, *c1.cam_from_previous);
    if (dt > 1e-3 || dr > 0.1) {
      report.problems.Warning(dataset.calibration_file,
                              "cam1 T_cn_cnm1 and the two T_cam_imu disagree by " +
                                  FormatDouble(std::round(dt * 1e4) / 10) + " mm, " +
                                  FormatDouble(std::round(dr * 100) / 100) + " deg");
    }
  }
}

void CheckPoseCoverage(const Dataset& dataset, FlightReport& report) {
  if (dataset.trajectory.empty()) return;
  report.poses = dataset.trajectory.size();
  report.pose_duration_s =
      static_cast<double>(dataset.trajectory.end_ns() - dataset.trajectory.start_ns()) * 1e-9;
  const auto max_gap_ns = static_cast<std::int64_t>(dataset.max_pose_gap_s * 1e9);
  for (const PoseGap& gap : dataset.trajectory.Gaps(max_gap_ns)) {
    if (report.pose_gaps++ < kListedPerKind) {
      report.problems.Warning(dataset.poses_file,
                              "no pose for " + FormatDouble((gap.to_ns - gap.from_ns) * 1e-9) +
                                  " s after t=" + std::to_string(gap.from_ns) + " ns");
    }
  }
  for (std::size_t c = 0; c < dataset.cameras.size(); ++c) {
    const CameraStream& stream = dataset.cameras[c];
    std::map<PoseLookup, std::size_t> uncovered;
    std::map<PoseLookup, std::string> first;
    for (std::size_t i = 0; i < stream.frames.size(); ++i) {
      const PoseLookup status = dataset.BodyPoseAtFrame(c, i).status;
      if (status == PoseLookup::kOk) continue;
      if (uncovered[status]++ == 0) first[status] = FrameHere(stream, stream.frames.frames()[i]);
      ++report.frames_without_pose;
    }
    for (const auto& [status, count] : uncovered) {
      report.problems.Warning(stream.folder + "/data.csv",
                              std::to_string(count) + " frame(s) " + ToString(status) + " of " +
                                  dataset.poses_file + ", first " + first[status]);
    }
  }
}

}  // namespace

FlightReport CheckFlight(const FlightCheckOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  Dataset dataset = ReadDatasetTolerant(options.dataset);
  FlightReport report;
  report.root = dataset.root;
  report.calibration_file = dataset.calibration_file;
  report.poses_file = dataset.poses_file;
  report.ground_truth_file = dataset.ground_truth_file;
  report.ground_truth_poses = dataset.ground_truth.size();
  if (!dataset.ground_truth.empty()) {
    report.ground_truth_duration_s =
        static_cast<double>(dataset.ground_truth.end_ns() - dataset.ground_truth.start_ns()) * 1e-9;
  }
  report.problems = dataset.problems;
  std::size_t total = 0;
  for (const CameraStream& s : dataset.cameras) total += s.frames.size();
  std::size_t headers_done = 0, decoded = 0;
  for (const CameraStream& stream : dataset.cameras) {
    CameraSummary summary;
    summary.name = stream.calibration.name;
    SummariseTiming(stream, summary, report.problems);
    if (options.check_images || options.decode_images) {
      const std::vector<char> decodable =
          CheckImages(options, stream, summary, report.problems, headers_done, total);
      CountUnlisted(stream, summary, report.problems);
      if (options.decode_images)
        DecodeImages(options, stream, decodable, summary, report.problems, decoded, total);
    }
    report.cameras.push_back(summary);
  }
  CheckStereo(dataset, report);
  CheckRig(dataset, report);
  CheckPoseCoverage(dataset, report);
  report.imu = CheckImu(dataset, options.imu, report.problems);
  report.seconds = SecondsSince(start);
  return report;
}

nlohmann::json ToJson(const FlightReport& r) {
  nlohmann::json j;
  j["root"] = r.root;
  j["calibration_file"] = r.calibration_file;
  j["poses_file"] = r.poses_file;
  if (r.ground_truth_file.empty()) {
    j["ground_truth"] = nullptr;
  } else {
    j["ground_truth"] = {{"file", r.ground_truth_file},
                         {"count", r.ground_truth_poses},
                         {"duration_s", r.ground_truth_duration_s}};
  }
  for (const CameraSummary& c : r.cameras) {
    j["cameras"].push_back({{"name", c.name},
                            {"frames", c.frames},
                            {"duration_s", c.duration_s},
                            {"rate_hz", c.rate_hz},
                            {"dropped_frames", c.dropped_frames},
                            {"image_width", c.image_width},
                            {"image_height", c.image_height},
                            {"bad_images", c.bad_images},
                            {"unlisted_images", c.unlisted_images}});
  }
  j["stereo"] = {{"pairs", r.stereo_pairs},
                 {"unpaired_frames", r.unpaired_frames},
                 {"max_skew_ms", r.max_stereo_skew_ms},
                 {"mean_skew_ms", r.mean_stereo_skew_ms},
                 {"baseline_m", r.baseline_m}};
  j["poses"] = {{"count", r.poses},
                {"duration_s", r.pose_duration_s},
                {"gaps", r.pose_gaps},
                {"frames_without_pose", r.frames_without_pose}};
  if (r.imu.present) {
    const ImuSummary& u = r.imu;
    j["imu"] = {{"folder", u.folder},
                {"samples", u.samples},
                {"rejected_rows", u.rejected_rows},
                {"duration_s", u.duration_s},
                {"rate_hz", u.rate_hz},
                {"nominal_rate_hz", u.nominal_rate_hz},
                {"gaps", u.gaps},
                {"dropped_samples", u.dropped_samples},
                {"max_gap_ms", u.max_gap_ms},
                {"saturated_samples", u.saturated_samples},
                {"frames_outside", u.frames_outside},
                {"noise_known", u.noise_known}};
    if (u.noise_known) {
      j["imu"]["noise"] = {{"gyroscope_noise_density", u.noise.gyro_noise_density},
                           {"gyroscope_random_walk", u.noise.gyro_random_walk},
                           {"accelerometer_noise_density", u.noise.accel_noise_density},
                           {"accelerometer_random_walk", u.noise.accel_random_walk}};
    }
  } else {
    j["imu"] = nullptr;
  }
  j["errors"] = r.problems.CountErrors();
  j["warnings"] = r.problems.CountWarnings();
  j["problems"] = nlohmann::json::array();
  for (const Problem& p : r.problems.items()) {
    j["problems"].push_back({{"severity", p.severity == Severity::kError ? "error" : "warning"},
                             {"place", p.place},
                             {"message", p.message}});
  }
  j["seconds"] = r.seconds;
  return j;
}

}  // namespace flue::io
