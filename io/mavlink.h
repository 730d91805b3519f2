#pragma once

// MAVLink 2 framing and the messages of the mission upload, written from the
// spec (mavlink.io, common.xml): STX 0xFD, 10-byte header, payload with its
// trailing zero bytes cut (the first byte is always kept), CRC-16/MCRF4XX over
// header and payload plus the message's CRC_EXTRA. Fields are little-endian and
// in wire order (sorted by size), extensions last. Signing: io/mavlink_signing.h.

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/mavlink_signing.h"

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

// How a received frame's signature checked out (kUnchecked: the parser has no key).
enum class SignatureCheck : std::uint8_t { kUnchecked, kUnsigned, kValid, kWrongKey, kReplayed };
// "unsigned", "signed with another key", ...
std::string SignatureCheckName(SignatureCheck check);

struct Frame {
  std::uint8_t sequence = 0;
  std::uint8_t system_id = 255;     // a ground station
  std::uint8_t component_id = 190;  // MAV_COMP_ID_MISSIONPLANNER
  std::uint32_t message_id = 0;
  std::vector<std::uint8_t> payload;  // full length (zero-extended when received)
  // Received frames only: the signature block, when the frame had one.
  bool is_signed = false;
  std::uint8_t link_id = 0;
  std::uint64_t timestamp = 0;  // 10 us units since 2015-01-01
  SignatureCheck signature = SignatureCheck::kUnchecked;
};

// CRC-16/MCRF4XX (the X.25 CRC MAVLink uses), accumulated over bytes.
std::uint16_t Crc(const std::uint8_t* data, std::size_t size, std::uint16_t crc = 0xFFFF);

// Serialises with trailing-zero truncation. Throws flue::Error for an unknown id.
std::vector<std::uint8_t> Encode(const Frame& frame);
// The same, signed: incompat flag 0x01 (covered by the CRC), then link id,
// `timestamp` (10 us units since 2015-01-01; the sender keeps it increasing) and
// the 48-bit signature.
std::vector<std::uint8_t> EncodeSigned(const Frame& frame, const Signing& signing,
                                       std::uint64_t timestamp);

// Splits a byte stream into frames: skips garbage, drops frames with a bad CRC
// or an unknown id (counted), keeps a partial frame for the next Feed. Given a
// key, it checks each frame's signature and timestamp and says so in
// Frame::signature; it still delivers every frame, the caller decides.
class Parser {
 public:
  // `oldest_timestamp`: a stream (system, component, link) first seen with an
  // older timestamp is a replay (the spec's one-minute rule; 0: no limit).
  void SetSigningKey(const SigningKey& key, std::uint64_t oldest_timestamp = 0);
  void Feed(const std::uint8_t* data, std::size_t size);
  std::optional<Frame> Next();
  std::size_t bad_crc() const { return bad_crc_; }

 private:
  SignatureCheck Check(const std::uint8_t* frame, std::size_t size, const Frame& f);

  std::vector<std::uint8_t> buffer_;
  std::deque<Frame> ready_;
  std::size_t bad_crc_ = 0;
  std::optional<SigningKey> key_;
  std::uint64_t oldest_timestamp_ = 0;
  std::map<std::uint32_t, std::uint64_t> last_timestamp_;  // by system, component, link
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
