#pragma once

// `flue import` of recordings that flue did not write: a simulated flight is
// written to a bag by an independent writer (write_mcap.mjs with @mcap/core,
// write_ros1_bag.py with Debian's rosbag, write_db3.py following rosbag2's
// SQLite schema), imported by the real flue binary, and the imported folder is
// compared with the flight it came from.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/flight_fixture.h"

namespace flue::import::testing {

// The simulated flight: 20 stereo pairs of 320x200 at 10 Hz, IMU at 200 Hz,
// poses at 100 Hz (mockup preset, seed 1, no ground-truth mesh), in temp/flight.
std::string SimulateFlight(const io::testing::TempDir& temp);

// The pose CSV the writers put on /filter/odom (a trajectory other than poses.csv).
std::string OdomSource(const std::string& flight);

// Empty when the writer can run here, else why not (for GTEST_SKIP).
std::string NodeWritersMissing();   // node + tests/import/writers/node_modules
std::string RosbagWriterMissing();  // /usr/bin/python3 with Debian's rosbag and PIL

// Shell command lines of the writers; `options` are appended as given.
std::string WriteMcapCommand(const std::string& flight, const std::string& out,
                             const std::string& options);
std::string WriteRos1BagCommand(const std::string& flight, const std::string& out,
                                const std::string& options);
std::string WriteDb3Command(const std::string& flight, const std::string& out,
                            const std::string& options);

// The reason `flue import RECORDING --list` gives when it does not read that
// format at all (the .bag and .db3 tests skip until it does); nullopt when it lists it.
std::optional<std::string> FormatNotSupported(const std::string& recording,
                                              const io::testing::TempDir& temp);

// `flue import RECORDING --out OUT --calib FLIGHT/camchain.yaml --poses /laser/pose
// --json` (without --calib when `calib` is false): fails the test unless it
// exits 0; its summary.
nlohmann::json Import(const std::string& recording, const std::string& out,
                      const std::string& flight, const io::testing::TempDir& temp,
                      bool calib = true);

// Empty when `flue import RECORDING --list` takes /cam0/camera_info for
// something, else the role it gives it ("not imported: type ... is not one flue
// reads" before flue read CameraInfo).
std::string CameraInfoNotRead(const std::string& recording, const io::testing::TempDir& temp);

// Gives both cameras of the flight's camchain.yaml equidistant (Kannala-Brandt)
// lenses with small coefficients (the images stay as they are).
void UseEquidistantLenses(const std::string& flight);

// The camchain flue wrote from CameraInfo and /tf_static says what the
// flight's camchain says: models, sizes and intrinsics (1e-12), distortion
// coefficients (1e-15), T_cam_imu and T_cn_cnm1 (1e-9).
void ExpectSameCalibration(const std::string& expected, const std::string& got);

// `flue check OUT --json` exits 0 with no errors.
void ExpectCheckClean(const std::string& out, const io::testing::TempDir& temp);

// What the imported PNGs must hold, given the source PNG (8-bit colour) and
// the encoding the writer put in the bag.
enum class Pixels {
  kExact,      // the source's pixels (rgb8, bgr8, png of them)
  kLuma,       // 8-bit grey: (77 R + 150 G + 29 B + 128) >> 8 (mono8)
  kLuma16,     // 16-bit grey: that luma * 257 (mono16)
  kBayerRggb,  // debayered: each pixel's measured RGGB channel kept exactly (1 px border aside)
  kLossy,      // JPEG: PSNR against the source of at least 30 dB
};

// Every frame of cam0 and cam1 of `flight` in `out` at the same stamp
// (`frames` of them, the first ones, or all when -1), its pixels as `pixels`.
void ExpectImagesFaithful(const std::string& flight, const std::string& out, Pixels pixels,
                          int frames = -1);

// The first `rows` rows (all when -1) of two EuRoC CSVs: same stamps, values
// equal within `tolerance` relative (1e-12: float formatting); quaternion
// columns of pose CSVs compared up to sign. Fails the test if `b` has fewer rows.
void ExpectCsvRowsEqual(const std::string& a, const std::string& b, int rows = -1,
                        double tolerance = 1e-12);

// `flue fast` on the source flight and on the imported folder: the same
// keyframes (stamps), poses within 1e-9 (m, quaternion; two runs on one folder
// differ by ~1e-12, Ceres' threads), the same mesh faces and vertices within
// 1e-6 m (float PLY).
void ExpectSameFastResult(const std::string& flight, const std::string& out,
                          const io::testing::TempDir& temp);

// All of the above for a whole flight imported with Import(): summary `s`
// says 20 + 20 frames, 20 pairs, 581 IMU rows, 291 poses, no problems; `flue
// check` is clean; images as `pixels`; IMU, poses.csv and both trajectories
// (/laser/pose, /filter/odom) the source's.
void ExpectFaithfulImport(const std::string& flight, const std::string& out,
                          const nlohmann::json& s, Pixels pixels, const io::testing::TempDir& temp);

}  // namespace flue::import::testing
