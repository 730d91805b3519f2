#pragma once

// Upload of a mission to a vehicle by the MAVLink mission protocol:
//   GCS  MISSION_COUNT(n)             -> vehicle
//   GCS <- MISSION_REQUEST_INT(seq)   (MISSION_REQUEST, id 40, answered the same way:
//   GCS  MISSION_ITEM_INT(seq)   ->    ArduPilot still sends it)
//        ... until every item was requested ...
//   GCS <- MISSION_ACK(result)
// A request that does not come within the timeout gets the last message sent
// again, up to `retries` times; duplicates and out-of-order requests are
// answered as asked. Only MAV_MISSION_ACCEPTED after all items counts as success.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/mission.h"
#include "io/progress.h"

namespace flue::io {

// A byte link to the vehicle (UDP socket, serial port, a test double).
class MavlinkLink {
 public:
  virtual ~MavlinkLink() = default;
  virtual void Send(const std::vector<std::uint8_t>& bytes) = 0;
  // Bytes received within `timeout`; empty when none came.
  virtual std::vector<std::uint8_t> Receive(std::chrono::milliseconds timeout) = 0;
};

// "udp:HOST:PORT" (the vehicle listens there; flue sends from an ephemeral port
// and takes replies on it) or "serial:/dev/ttyACM0:57600". Throws flue::InputError
// for a malformed address, flue::IoError when it cannot be opened.
std::unique_ptr<MavlinkLink> OpenMavlinkLink(const std::string& address);

struct UploadOptions {
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 1;
  std::uint8_t own_system = 255;            // a ground station
  std::uint8_t own_component = 190;         // MAV_COMP_ID_MISSIONPLANNER
  std::chrono::milliseconds timeout{1500};  // per expected reply
  int retries = 5;                          // re-sends of one message before giving up
  ProgressCallback progress;                // stage "upload", items requested

  std::string Check() const;
};

struct UploadSummary {
  std::size_t items = 0;
  std::size_t messages_sent = 0;
  std::size_t resent = 0;  // re-sends after a timeout
  std::size_t requests_received = 0;
  std::size_t duplicate_requests = 0;
  double seconds = 0;
};

// Throws flue::IoError naming what failed: no answer after the retries, a
// MISSION_ACK other than ACCEPTED (its MAV_MISSION_RESULT name), an early ACK.
UploadSummary UploadMission(const Mission& mission, MavlinkLink& link,
                            const UploadOptions& options);

}  // namespace flue::io
