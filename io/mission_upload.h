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
// Whatever the vehicle sends, the upload ends: other messages (HEARTBEATs) do
// not restart the wait for a reply, a run of messages that bring no new item
// request ends it (a vehicle asking for item 0 forever), and so does the overall
// deadline. With signing on, every frame flue sends is signed and replies that
// are unsigned, signed with another key or replayed are refused.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/mavlink_signing.h"
#include "io/mission.h"
#include "io/progress.h"

namespace flue::io {

// A byte link to the vehicle (UDP socket, serial port, a test double).
class MavlinkLink {
 public:
  virtual ~MavlinkLink() = default;
  virtual void Send(const std::vector<std::uint8_t>& bytes) = 0;
  // Bytes received within `timeout`; empty only when none came in all that time.
  virtual std::vector<std::uint8_t> Receive(std::chrono::milliseconds timeout) = 0;
};

// "udp:HOST:PORT" (the vehicle listens there; flue sends from an ephemeral port
// and takes replies on it) or "serial:/dev/ttyACM0:57600". Throws flue::InputError
// for a malformed address, flue::IoError when it cannot be opened.
std::unique_ptr<MavlinkLink> OpenMavlinkLink(const std::string& address);

struct UploadOptions {
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 1;
  std::uint8_t own_system = 255;               // a ground station
  std::uint8_t own_component = 190;            // MAV_COMP_ID_MISSIONPLANNER
  std::chrono::milliseconds timeout{1500};     // per expected reply
  int retries = 5;                             // re-sends of one message before giving up
  std::chrono::milliseconds deadline{120000};  // the whole upload, 1 s to 1 h
  // Messages from the vehicle in a row that bring no progress (a request for an
  // item not asked for before, or the final ACK): duplicate requests, other
  // messages, refused frames. 1 to 10000.
  int max_unproductive = 50;
  std::optional<mavlink::Signing> signing;  // sign what flue sends, refuse unsigned replies
  ProgressCallback progress;                // stage "upload", items requested

  std::string Check() const;
};

struct UploadSummary {
  std::size_t items = 0;
  std::size_t messages_sent = 0;
  std::size_t resent = 0;  // re-sends after a timeout
  std::size_t requests_received = 0;
  std::size_t duplicate_requests = 0;
  std::size_t ignored = 0;  // frames from the vehicle that were not mission replies (HEARTBEAT)
  std::size_t refused = 0;  // frames refused by the signature check
  double seconds = 0;
};

// Throws flue::IoError naming what failed: no answer after the retries, a
// MISSION_ACK other than ACCEPTED (its MAV_MISSION_RESULT name), an early ACK,
// too many messages without progress, the deadline; with signing, how many
// replies were refused and why.
UploadSummary UploadMission(const Mission& mission, MavlinkLink& link,
                            const UploadOptions& options);

}  // namespace flue::io
