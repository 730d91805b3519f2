#include "io/dataset.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io/error.h"
#include "io/kalibr.h"
#include "io/pose_file.h"

namespace flue::io {

namespace fs = std::filesystem;

std::string DatasetOptions::Check() const {
  if (root.empty()) return "no flight folder given";
  if (!(stereo_tolerance > 0 && stereo_tolerance <= 0.5)) {
    return "stereo tolerance must be in (0, 0.5] of a frame period";
  }
  if (!(max_pose_gap_s > 0)) return "maximum pose gap must be positive";
  return {};
}

std::string CameraStream::RelativePath(std::size_t i) const {
  std::string path = folder;
  path += "/data/";
  path += frames.frames().at(i).file;
  return path;
}

std::optional<StereoRig> Dataset::Rig() const {
  if (cameras.size() < 2 || cameras[0].calibration.name != "cam0" ||
      cameras[1].calibration.name != "cam1") {
    return std::nullopt;
  }
  std::vector<CameraCalibration> calibs = {cameras[0].calibration, cameras[1].calibration};
  const auto cam1_from_cam0 = Cam1FromCam0(calibs);
  if (!cam1_from_cam0) return std::nullopt;
  return StereoRig{calibs[0].camera, calibs[1].camera, *cam1_from_cam0};
}

PoseSample Dataset::BodyPoseAtFrame(std::size_t c, std::size_t i) const {
  const CameraStream& stream = cameras.at(c);
  const auto shift_ns =
      static_cast<std::int64_t>(std::llround(stream.calibration.timeshift_cam_imu_s * 1e9));
  return trajectory.At(stream.frames.frames().at(i).t_ns + shift_ns,
                       static_cast<std::int64_t>(max_pose_gap_s * 1e9));
}

std::int64_t MedianFramePeriodNs(const FrameIndex& frames) {
  const auto& f = frames.frames();
  if (f.size() < 2) return 0;
  std::vector<std::int64_t> periods;
  periods.reserve(f.size() - 1);
  for (std::size_t i = 1; i < f.size(); ++i) periods.push_back(f[i].t_ns - f[i - 1].t_ns);
  const auto middle = periods.begin() + static_cast<std::ptrdiff_t>(periods.size() / 2);
  std::nth_element(periods.begin(), middle, periods.end());
  return *middle;
}

namespace {

std::vector<std::string> CameraFolders(const fs::path& mav0) {
  std::vector<std::string> names;
  for (int i = 0; fs::is_directory(mav0 / ("cam" + std::to_string(i))); ++i) {
    names.push_back("cam" + std::to_string(i));
  }
  return names;
}

// Kalibr calibration file: explicit, camchain.yaml, or the one *camchain*.yaml.
std::string FindCamchain(const fs::path& root, Problems& problems) {
  if (fs::is_regular_file(root / "camchain.yaml")) return (root / "camchain.yaml").string();
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(root, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.find("camchain") != std::string::npos &&
        entry.path().extension() == ".yaml") {
      found.push_back(entry.path().string());
    }
  }
  std::sort(found.begin(), found.end());
  if (found.size() > 1) {
    problems.Warning(".", "several camchain files; using " +
                              fs::path(found[0]).filename().string() + " (pass --calib to choose)");
  }
  return found.empty() ? std::string() : found[0];
}

constexpr const char* kEurocGroundTruth = "mav0/state_groundtruth_estimate0/data.csv";

// The onboard estimate only: EuRoC's state_groundtruth_estimate0 is truth, and
// taking it as the prior would make every reported improvement meaningless.
std::string FindPoses(const fs::path& root) {
  for (const char* candidate : {"poses.csv", "poses.tum", "poses.txt"}) {
    if (fs::is_regular_file(root / candidate)) return (root / candidate).string();
  }
  return {};
}

void ReadCalibration(const DatasetOptions& options, const std::vector<std::string>& folders,
                     Dataset& dataset, std::vector<CameraCalibration>& calibs) {
  const fs::path root(options.root);
  std::string camchain = options.calibration_path;
  if (!camchain.empty() && !fs::is_regular_file(camchain)) {
    dataset.problems.Error(camchain, "calibration file does not exist");
    return;
  }
  if (camchain.empty()) camchain = FindCamchain(root, dataset.problems);
  if (!camchain.empty()) {
    dataset.calibration_file = RelativePlace(options.root, camchain);
    CalibrationContents contents = ReadCamchainTolerant(camchain, dataset.calibration_file);
    dataset.problems.Append(contents.problems);
    calibs = std::move(contents.cameras);
    return;
  }
  for (const std::string& name : folders) {
    const fs::path yaml = root / "mav0" / name / "sensor.yaml";
    const std::string place = "mav0/" + name + "/sensor.yaml";
    if (!fs::is_regular_file(yaml)) {
      dataset.problems.Error(place,
                             "missing, and the flight has no camchain.yaml; "
                             "give the Kalibr calibration with --calib");
      continue;
    }
    CalibrationContents contents = ReadEurocSensorYamlTolerant(yaml.string(), place, name);
    dataset.problems.Append(contents.problems);
    for (auto& c : contents.cameras) calibs.push_back(std::move(c));
  }
  dataset.calibration_file = "mav0/camN/sensor.yaml";
}

void ReadStreams(const DatasetOptions& options, const std::vector<std::string>& folders,
                 const std::vector<CameraCalibration>& calibs, Dataset& dataset) {
  const fs::path mav0 = fs::path(options.root) / "mav0";
  for (const CameraCalibration& calib : calibs) {
    if (std::find(folders.begin(), folders.end(), calib.name) == folders.end()) {
      dataset.problems.Error(
          "mav0/" + calib.name,
          "folder missing, but " + dataset.calibration_file + " calibrates " + calib.name);
      continue;
    }
    CameraStream stream;
    stream.folder = "mav0/" + calib.name;
    stream.calibration = calib;
    const fs::path csv = mav0 / calib.name / "data.csv";
    if (!fs::is_regular_file(csv)) {
      dataset.problems.Error(stream.folder + "/data.csv", "missing");
      continue;
    }
    FrameIndexContents contents = ReadFrameIndexTolerant(
        csv.string(), (mav0 / calib.name / "data").string(), stream.folder + "/data.csv");
    dataset.problems.Append(contents.problems);
    stream.frames = std::move(contents.index);
    dataset.cameras.push_back(std::move(stream));
  }
  for (const std::string& name : folders) {
    const bool calibrated = std::any_of(calibs.begin(), calibs.end(),
                                        [&](const CameraCalibration& c) { return c.name == name; });
    if (!calibrated && !dataset.calibration_file.empty()) {
      dataset.problems.Warning("mav0/" + name,
                               "has no calibration in " + dataset.calibration_file + "; ignored");
    }
  }
}

void ReadPoses(const DatasetOptions& options, Dataset& dataset) {
  if (options.poses_path == "none") return;
  std::string path = options.poses_path;
  if (!path.empty() && !fs::is_regular_file(path)) {
    dataset.problems.Error(path, "pose file does not exist");
    return;
  }
  if (path.empty()) path = FindPoses(options.root);
  if (path.empty()) {
    const bool truth = fs::is_regular_file(fs::path(options.root) / kEurocGroundTruth);
    dataset.problems.Warning(
        ".", std::string("no pose file (looked for poses.csv, poses.tum, poses.txt; give one "
                         "with --poses)") +
                 (truth ? std::string("; ") + kEurocGroundTruth +
                              " is the flight's ground truth, not used as its poses"
                        : std::string()));
    return;
  }
  dataset.poses_file = RelativePlace(options.root, path);
  PoseFileContents contents = ReadPoseFileTolerant(path, dataset.poses_file);
  dataset.problems.Append(contents.problems);
  dataset.trajectory = std::move(contents.trajectory);
}

void ReadImu(const DatasetOptions& options, Dataset& dataset) {
  const fs::path folder = fs::path(options.root) / "mav0" / "imu0";
  if (!fs::is_directory(folder)) return;
  ImuStream imu;
  const std::string csv = imu.folder + "/data.csv";
  if (!fs::is_regular_file(folder / "data.csv")) {
    dataset.problems.Error(csv, "missing, but the flight has an imu0 folder");
    return;
  }
  ImuCsvContents contents = ReadImuCsvTolerant((folder / "data.csv").string(), csv);
  dataset.problems.Append(contents.problems);
  imu.samples = std::move(contents.samples);
  imu.rejected_rows = contents.rejected_rows;
  const std::string yaml = imu.folder + "/sensor.yaml";
  if (fs::is_regular_file(folder / "sensor.yaml")) {
    ImuCalibrationContents calib = ReadImuSensorYamlTolerant((folder / "sensor.yaml").string(), yaml);
    dataset.problems.Append(calib.problems);
    imu.calibration = calib.calibration;
  } else {
    dataset.problems.Warning(yaml, "missing: the IMU's noise densities and rate are unknown");
  }
  dataset.imu = std::move(imu);
}

void ReadGroundTruth(const DatasetOptions& options, Dataset& dataset) {
  if (options.ground_truth_path == "none") return;
  std::string path = options.ground_truth_path;
  if (!path.empty() && !fs::is_regular_file(path)) {
    dataset.problems.Error(path, "ground truth file does not exist");
    return;
  }
  const fs::path euroc = fs::path(options.root) / kEurocGroundTruth;
  if (path.empty() && fs::is_regular_file(euroc)) path = euroc.string();
  if (path.empty()) return;
  dataset.ground_truth_file = RelativePlace(options.root, path);
  PoseFileContents contents = ReadPoseFileTolerant(path, dataset.ground_truth_file);
  dataset.problems.Append(contents.problems);
  dataset.ground_truth = std::move(contents.trajectory);
}

// Pairs each cam0 frame with the nearest unused cam1 frame within the tolerance.
std::vector<StereoPair> PairFrames(const FrameIndex& a, const FrameIndex& b,
                                   std::int64_t tolerance_ns) {
  std::vector<StereoPair> pairs;
  const auto& fa = a.frames();
  const auto& fb = b.frames();
  std::size_t j = 0;
  for (std::size_t i = 0; i < fa.size(); ++i) {
    while (j < fb.size() && fb[j].t_ns < fa[i].t_ns - tolerance_ns) ++j;
    // Nearest of the candidates fb[j], fb[j + 1] (both may be in range).
    std::size_t best = j;
    if (j + 1 < fb.size() &&
        std::llabs(fb[j + 1].t_ns - fa[i].t_ns) < std::llabs(fb[j].t_ns - fa[i].t_ns)) {
      best = j + 1;
    }
    if (best < fb.size() && std::llabs(fb[best].t_ns - fa[i].t_ns) <= tolerance_ns) {
      pairs.push_back({i, best, fb[best].t_ns - fa[i].t_ns});
      j = best + 1;
    }
  }
  return pairs;
}

}  // namespace

Dataset ReadDatasetTolerant(const DatasetOptions& options) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  Dataset dataset;
  dataset.root = options.root;
  dataset.max_pose_gap_s = options.max_pose_gap_s;
  const fs::path root(options.root);
  if (!fs::is_directory(root)) {
    dataset.problems.Error(options.root, "is not a folder");
    return dataset;
  }
  if (!fs::is_directory(root / "mav0")) {
    dataset.problems.Error(options.root, "has no mav0 folder (expected an EuRoC/ASL recording)");
    return dataset;
  }
  const std::vector<std::string> folders = CameraFolders(root / "mav0");
  if (folders.empty()) dataset.problems.Error("mav0", "has no camera folders (cam0, cam1, ...)");
  std::vector<CameraCalibration> calibs;
  ReadCalibration(options, folders, dataset, calibs);
  ReadStreams(options, folders, calibs, dataset);
  ReadPoses(options, dataset);
  ReadGroundTruth(options, dataset);
  ReadImu(options, dataset);
  if (dataset.cameras.size() >= 2 && dataset.cameras[1].calibration.name == "cam1") {
    const std::int64_t period = MedianFramePeriodNs(dataset.cameras[0].frames);
    const auto tolerance =
        period > 0 ? static_cast<std::int64_t>(options.stereo_tolerance * period) : 1'000'000;
    dataset.stereo_pairs =
        PairFrames(dataset.cameras[0].frames, dataset.cameras[1].frames, tolerance);
  }
  return dataset;
}

Dataset LoadDataset(const DatasetOptions& options) {
  Dataset dataset = ReadDatasetTolerant(options);
  dataset.problems.ThrowIfErrors(options.root);
  return dataset;
}

}  // namespace flue::io
