// The flight reader (flue check's): Kalibr camchain YAML, the cameras' and the
// IMU's data.csv, the IMU's sensor.yaml and the pose file, CSV or TUM, from one
// input cut at NUL bytes. Reading is tolerant: bad content becomes problems,
// never an exception.

#include "io/dataset.h"
#include "io/kalibr.h"
#include "io/pose_file.h"
#include "tests/fuzz/fuzz_files.h"

namespace {

const char* const kFiles[] = {
    "camchain.yaml",      "mav0/cam0/data.csv",    "mav0/cam1/data.csv",   "poses.csv",
    "mav0/imu0/data.csv", "mav0/imu0/sensor.yaml", "mav0/cam0/sensor.yaml"};
constexpr int kFileCount = sizeof(kFiles) / sizeof(kFiles[0]);

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const flue::fuzz::Scratch scratch;
  const std::vector<std::string> parts = flue::fuzz::Split(data, size, kFileCount);
  scratch.Remove("poses.tum");
  for (int i = 0; i < kFileCount; ++i) {
    std::string name = kFiles[i];
    const bool present = i < static_cast<int>(parts.size());
    // The pose file as TUM when its first byte is odd: the format guess then
    // reads the content, not the name.
    // Only one of the two: a poses.csv left by an earlier input would make
    // this input's outcome depend on the order inputs run in.
    if (i == 3 && present && !parts[3].empty() && (parts[3][0] & 1)) {
      name = "poses.tum";
      scratch.Remove(kFiles[3]);
    }
    if (present) {
      scratch.Write(name, parts[i]);
    } else {
      scratch.Remove(name);
    }
  }
  flue::fuzz::ExpectOnlyFlueErrors([&] {
    flue::io::DatasetOptions options;
    options.root = scratch.root().string();
    const flue::io::Dataset dataset = flue::io::ReadDatasetTolerant(options);
    for (const auto& pair : dataset.stereo_pairs) {
      flue::fuzz::Require(dataset.cameras.size() >= 2, "stereo pairs need two cameras");
      flue::fuzz::Require(pair.frame0 < dataset.cameras[0].frames.size() &&
                              pair.frame1 < dataset.cameras[1].frames.size(),
                          "stereo pair indices within the frame lists");
    }
  });
  flue::fuzz::ExpectOnlyFlueErrors(
      [&] { flue::io::ReadCamchainTolerant((scratch.root() / kFiles[0]).string(), kFiles[0]); });
  return 0;
}
