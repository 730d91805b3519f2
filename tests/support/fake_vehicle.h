#pragma once

// The node-mavlink fake vehicle (tests/app/vehicle/fake_vehicle.mjs) as a child
// process on a free loopback UDP port, for the upload tests and benchmark.

#include <string>
#include <vector>

#include <sys/types.h>

namespace flue::io::testing {

// True when scripts/setup.sh installed node-mavlink beside the script. When it
// did not, the calling test fails (its GTEST_SKIP reads as a failure) unless
// the environment sets FLUE_ALLOW_MISSING_PEERS=1: in CI a missing peer must
// not pass as a skip.
bool HaveNodeMavlink();

class FakeVehicle {
 public:
  // `extra`: the script's options (--mode, --drop, ...); `out`: where it stores the items.
  FakeVehicle(const std::vector<std::string>& extra, const std::string& out);
  ~FakeVehicle();
  FakeVehicle(const FakeVehicle&) = delete;
  FakeVehicle& operator=(const FakeVehicle&) = delete;
  bool ready() const { return ready_; }
  std::string address() const { return "udp:127.0.0.1:" + std::to_string(port_); }

 private:
  int port_;
  pid_t pid_ = -1;
  bool ready_ = false;
};

}  // namespace flue::io::testing
