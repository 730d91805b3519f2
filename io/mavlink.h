#pragma once

// MAVLink 2 framing and the messages of the mission upload, written from the
// spec (mavlink.io, common.xml): STX 0xFD, 10-byte header, payload with its
// trailing zero bytes cut (the first byte is always kept), CRC-16/MCRF4XX over
// header and payload plus the message's CRC_EXTRA. Fields are little-endian and
// in wire order (sorted by size), extensions last.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace flue::io::mavlink {

constexpr std::uint8_t kStxV2 = 0xFD;

// Message ids and CRC_EXTRA (common.xml).
enum MessageId : std::uint32_t {
  kHeartbeat = 0,
  kMissionRequest = 40,
  kMissionCount = 44,
  kMissionAck = 47,
  kMissionRequestInt = 51,
  kMissionItemInt = 73,
};
// CRC_EXTRA of a message id; nullopt for ids this module does not know.
std::optional<std::uint8_t> CrcExtra(std::uint32_t message_id);

// MAV_MISSION_RESULT.
enum MissionResult : std::uint8_t {
  kMissionAccepted = 0,
  kMissionError = 1,
  kMissionUnsupportedFrame = 2,
  kMissionUnsupported = 3,
  kMissionNoSpace = 4,
  kMissionInvalid = 5,
  kMissionInvalidSequence = 13,
  kMissionDenied = 14,
  kMissionOperationCancelled = 15,
};
// "MAV_MISSION_NO_SPACE" etc.
std::string MissionResultName(std::uint8_t result);

struct Frame {
  std::uint8_t sequence = 0;
  std::uint8_t system_id = 255;     // a ground station
  std::uint8_t component_id = 190;  // MAV_COMP_ID_MISSIONPLANNER
  std::uint32_t message_id = 0;
  std::vector<std::uint8_t> payload;  // full length (zero-extended when received)
};

// CRC-16/MCRF4XX (the X.25 CRC MAVLink uses), accumulated over bytes.
std::uint16_t Crc(const std::uint8_t* data, std::size_t size, std::uint16_t crc = 0xFFFF);

// Serialises with trailing-zero truncation. Throws flue::Error for an unknown id.
std::vector<std::uint8_t> Encode(const Frame& frame);

// Splits a byte stream into frames: skips garbage, drops frames with a bad CRC
// or an unknown id (counted), keeps a partial frame for the next Feed.
class Parser {
 public:
  void Feed(const std::uint8_t* data, std::size_t size);
  std::optional<Frame> Next();
  std::size_t bad_crc() const { return bad_crc_; }

 private:
  std::vector<std::uint8_t> buffer_;
  std::vector<Frame> ready_;
  std::size_t bad_crc_ = 0;
};

// The mission messages, with their wire layouts.
struct MissionCount {
  std::uint16_t count = 0;
  std::uint8_t target_system = 1, target_component = 1, mission_type = 0;
};
struct MissionRequest {  // MISSION_REQUEST_INT and the older MISSION_REQUEST share it
  std::uint16_t seq = 0;
  std::uint8_t target_system = 0, target_component = 0, mission_type = 0;
};
struct MissionItemInt {
  std::array<float, 4> params{0, 0, 0, 0};
  std::int32_t x = 0, y = 0;  // latitude, longitude in degrees * 1e7 (global frames)
  float z = 0;
  std::uint16_t seq = 0, command = 0;
  std::uint8_t target_system = 1, target_component = 1, frame = 0, current = 0, autocontinue = 1,
               mission_type = 0;
};
struct MissionAck {
  std::uint8_t target_system = 0, target_component = 0, type = 0, mission_type = 0;
};

std::vector<std::uint8_t> Pack(const MissionCount& m);
std::vector<std::uint8_t> Pack(const MissionRequest& m);
std::vector<std::uint8_t> Pack(const MissionItemInt& m);
std::vector<std::uint8_t> Pack(const MissionAck& m);
MissionCount UnpackMissionCount(const std::vector<std::uint8_t>& payload);
MissionRequest UnpackMissionRequest(const std::vector<std::uint8_t>& payload);
MissionItemInt UnpackMissionItemInt(const std::vector<std::uint8_t>& payload);
MissionAck UnpackMissionAck(const std::vector<std::uint8_t>& payload);

}  // namespace flue::io::mavlink
