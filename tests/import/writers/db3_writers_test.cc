// rosbag2 SQLite3 bags (a folder: NAME_0.db3 + metadata.yaml) written by
// write_db3.py through Python's sqlite3 after rosbag2's schema, with CDR from
// @foxglove/rosmsg2-serialization, imported by the flue binary. Skipped while
// `flue import BAG_DIR --list` says it does not read them.

#include <gtest/gtest.h>

#include "tests/import/writers/independent_import.h"

namespace flue::import::testing {
namespace {

using io::testing::RunShell;
using io::testing::TempDir;

void ImportAndCompare(const std::string& options, Pixels pixels) {
  if (const std::string missing = NodeWritersMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  const std::string bag = temp / "rosbag2_flight";
  const auto written = RunShell(WriteDb3Command(flight, bag, options), temp);
  ASSERT_EQ(written.exit_code, 0) << written.out << written.err;
  if (const auto reason = FormatNotSupported(bag, temp))
    GTEST_SKIP() << "flue import does not read rosbag2 .db3 bags yet: " << *reason;
  const std::string out = temp / "imported";
  ExpectFaithfulImport(flight, out, Import(bag, out, flight, temp), pixels, temp);
}

// Schema 4: message_definitions holds the ros2msg text of every type.
TEST(Db3Writers, JazzySchemaRgb8) {
  ImportAndCompare("--distro jazzy --image raw --encoding rgb8", Pixels::kExact);
}

// Schema 3: no message definitions in the bag; flue must know the types.
TEST(Db3Writers, HumbleSchemaPngCompressedImage) {
  ImportAndCompare("--distro humble --image png --encoding bgr8", Pixels::kExact);
}

TEST(Db3Writers, JazzySchemaBayerRggb8) {
  ImportAndCompare("--distro jazzy --image raw --encoding bayer_rggb8", Pixels::kBayerRggb);
}

// No --calib: the camchain comes from /camN/camera_info and /tf_static.
TEST(Db3Writers, CalibrationFromCameraInfoAndTfStatic) {
  if (const std::string missing = NodeWritersMissing(); !missing.empty()) GTEST_SKIP() << missing;
  TempDir temp;
  const std::string flight = SimulateFlight(temp);
  const std::string bag = temp / "rosbag2_flight";
  const auto written = RunShell(WriteDb3Command(flight, bag, "--distro jazzy"), temp);
  ASSERT_EQ(written.exit_code, 0) << written.out << written.err;
  if (const auto reason = FormatNotSupported(bag, temp))
    GTEST_SKIP() << "flue import does not read rosbag2 .db3 bags yet: " << *reason;
  if (const std::string role = CameraInfoNotRead(bag, temp); !role.empty())
    GTEST_SKIP() << "flue import does not read sensor_msgs/CameraInfo yet: " << role;
  const std::string out = temp / "imported";
  ASSERT_FALSE(Import(bag, out, flight, temp, /*calib=*/false).is_null());
  ExpectSameCalibration(flight + "/camchain.yaml", out + "/camchain.yaml");
  ExpectCheckClean(out, temp);
}

}  // namespace
}  // namespace flue::import::testing
