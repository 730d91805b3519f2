// Mission upload of 100 items over loopback UDP to the node-mavlink fake vehicle
// with 20 % of packets lost each way and 10 % duplicated. Goal (missions issue):
// < 3 s. Peer in the same run: the same upload without loss. The vehicle's own
// re-request timeout is a property of the vehicle, flue's timeout an option: several
// pairs are shown.
//
//   build/tests/bench/flue_bench_upload   (needs scripts/setup.sh's node-mavlink)

#include <cstdio>
#include <string>
#include <vector>

#include "io/mission_upload.h"
#include "tests/support/fake_vehicle.h"

namespace {

double Upload(const std::string& drop, const std::string& retry_ms, int gcs_timeout_ms) {
  flue::io::testing::FakeVehicle vehicle(
      {"--drop", drop, "--dup", "0.1", "--retry-ms", retry_ms, "--seed", "7"}, "/dev/null");
  if (!vehicle.ready()) return -1;
  flue::io::Mission mission;
  for (int i = 0; i < 100; ++i) {
    flue::io::MissionItem item;
    item.latitude_deg = 51.4865 + 1e-6 * i;
    item.longitude_deg = 7.0434;
    item.altitude_m = static_cast<float>(i) * 0.1f;
    mission.items.push_back(item);
  }
  flue::io::UploadOptions options;
  options.timeout = std::chrono::milliseconds(gcs_timeout_ms);
  double seconds = -1;
  try {
    const auto link = flue::io::OpenMavlinkLink(vehicle.address());
    seconds = flue::io::UploadMission(mission, *link, options).seconds;
  } catch (const std::exception& e) {
    std::printf("upload failed: %s\n", e.what());
  }
  return seconds;
}

}  // namespace

int main() {
  const double lossless = Upload("0", "100", 250);
  bool met = false;
  // (vehicle re-request, flue's timeout): whichever side notices a loss first re-sends.
  for (const auto& [retry, timeout] :
       {std::pair{"100", 250}, std::pair{"100", 50}, std::pair{"50", 250}}) {
    const double lossy = Upload("0.2", retry, timeout);
    met = met || (lossy >= 0 && lossy < 3);
    std::printf(
        "100 items, 20 %% loss, vehicle re-request %s ms, flue timeout %d ms: %.2f s (goal < 3 s: "
        "%s); "
        "lossless %.3f s, ratio %.1fx\n",
        retry, timeout, lossy, lossy >= 0 && lossy < 3 ? "met" : "MISSED", lossless,
        lossy / lossless);
  }
  return met ? 0 : 1;
}
