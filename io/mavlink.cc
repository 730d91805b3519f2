#include "io/mavlink.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "io/error.h"

namespace flue::io::mavlink {

namespace {

constexpr std::size_t kHeaderSize = 10;  // STX .. msgid
constexpr std::size_t kChecksumSize = 2;

// Full payload lengths (base fields and the extensions flue writes).
std::size_t FullLength(std::uint32_t id) {
  switch (id) {
    case kHeartbeat:
      return 9;
    case kMissionRequest:  // seq, target system and component, mission type
    case kMissionCount:    // count, target system and component, mission type
    case kMissionRequestInt:
      return 5;
    case kMissionAck:
      return 4;
    case kMissionItemInt:
      return 38;
  }
  return 0;
}

class Writer {
 public:
  explicit Writer(std::size_t size) : bytes_(size, 0) {}
  template <typename T>
  void Put(std::size_t offset, T value) {
    std::memcpy(bytes_.data() + offset, &value,
                sizeof(T));  // little-endian host (static_assert below)
  }
  std::vector<std::uint8_t> Take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
};

template <typename T>
T Get(const std::vector<std::uint8_t>& p, std::size_t offset) {
  T value{};
  if (offset + sizeof(T) <= p.size()) std::memcpy(&value, p.data() + offset, sizeof(T));
  return value;
}

static_assert(std::endian::native == std::endian::little, "MAVLink fields are little-endian");

}  // namespace

std::optional<std::uint8_t> CrcExtra(std::uint32_t id) {
  switch (id) {
    case kHeartbeat:
      return 50;
    case kMissionRequest:
      return 230;
    case kMissionCount:
      return 221;
    case kMissionAck:
      return 153;
    case kMissionRequestInt:
      return 196;
    case kMissionItemInt:
      return 38;
  }
  return std::nullopt;
}

std::string MissionResultName(std::uint8_t r) {
  static const char* names[] = {"MAV_MISSION_ACCEPTED",
                                "MAV_MISSION_ERROR",
                                "MAV_MISSION_UNSUPPORTED_FRAME",
                                "MAV_MISSION_UNSUPPORTED",
                                "MAV_MISSION_NO_SPACE",
                                "MAV_MISSION_INVALID",
                                "MAV_MISSION_INVALID_PARAM1",
                                "MAV_MISSION_INVALID_PARAM2",
                                "MAV_MISSION_INVALID_PARAM3",
                                "MAV_MISSION_INVALID_PARAM4",
                                "MAV_MISSION_INVALID_PARAM5_X",
                                "MAV_MISSION_INVALID_PARAM6_Y",
                                "MAV_MISSION_INVALID_PARAM7",
                                "MAV_MISSION_INVALID_SEQUENCE",
                                "MAV_MISSION_DENIED",
                                "MAV_MISSION_OPERATION_CANCELLED"};
  return r < std::size(names) ? names[r] : "MAV_MISSION_RESULT " + std::to_string(r);
}

std::uint16_t Crc(const std::uint8_t* data, std::size_t size, std::uint16_t crc) {
  for (std::size_t i = 0; i < size; ++i) {
    std::uint8_t tmp = data[i] ^ static_cast<std::uint8_t>(crc & 0xff);
    tmp ^= static_cast<std::uint8_t>(tmp << 4);
    crc = static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
  }
  return crc;
}

std::string SignatureCheckName(SignatureCheck check) {
  switch (check) {
    case SignatureCheck::kUnchecked:
      return "not checked";
    case SignatureCheck::kUnsigned:
      return "unsigned";
    case SignatureCheck::kValid:
      return "validly signed";
    case SignatureCheck::kWrongKey:
      return "signed with another key";
    case SignatureCheck::kReplayed:
      return "replayed (old signature timestamp)";
  }
  return "unknown";
}

namespace {

std::vector<std::uint8_t> EncodeFrame(const Frame& f, std::uint8_t incompat) {
  const auto extra = CrcExtra(f.message_id);
  if (!extra)
    throw Error("MAVLink message " + std::to_string(f.message_id) + " is not known to flue");
  std::size_t length = f.payload.size();
  while (length > 1 && f.payload[length - 1] == 0)
    --length;  // trailing zeros go, the first byte stays
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderSize + length + kChecksumSize + kSignatureSize);
  for (const std::uint8_t byte :
       {kStxV2, static_cast<std::uint8_t>(length), incompat, std::uint8_t{0} /* compat */,
        f.sequence, f.system_id, f.component_id, static_cast<std::uint8_t>(f.message_id & 0xff),
        static_cast<std::uint8_t>((f.message_id >> 8) & 0xff),
        static_cast<std::uint8_t>((f.message_id >> 16) & 0xff)}) {
    out.push_back(byte);
  }
  for (std::size_t i = 0; i < length; ++i) out.push_back(f.payload[i]);
  std::uint16_t crc = Crc(out.data() + 1, out.size() - 1);
  crc = Crc(&*extra, 1, crc);
  out.push_back(static_cast<std::uint8_t>(crc & 0xff));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
  return out;
}

std::uint64_t ReadTimestamp(const std::uint8_t* p) {
  std::uint64_t t = 0;
  for (int i = 5; i >= 0; --i) t = (t << 8) | p[i];
  return t;
}

}  // namespace

std::vector<std::uint8_t> Encode(const Frame& f) { return EncodeFrame(f, 0); }

std::vector<std::uint8_t> EncodeSigned(const Frame& f, const Signing& signing,
                                       std::uint64_t timestamp) {
  std::vector<std::uint8_t> out = EncodeFrame(f, kIncompatSigned);
  out.push_back(signing.link_id);
  for (int i = 0; i < 6; ++i) out.push_back(static_cast<std::uint8_t>(timestamp >> (8 * i)));
  const std::array<std::uint8_t, 6> signature = Signature48(signing.key, out.data(), out.size());
  out.insert(out.end(), signature.begin(), signature.end());
  return out;
}

void Parser::SetSigningKey(const SigningKey& key, std::uint64_t oldest_timestamp) {
  key_ = key;
  oldest_timestamp_ = oldest_timestamp;
  last_timestamp_.clear();
}

SignatureCheck Parser::Check(const std::uint8_t* frame, std::size_t size, const Frame& f) {
  if (!key_) return SignatureCheck::kUnchecked;
  if (!f.is_signed) return SignatureCheck::kUnsigned;
  const std::array<std::uint8_t, 6> expected = Signature48(*key_, frame, size - 6);
  if (!std::equal(expected.begin(), expected.end(), frame + size - 6))
    return SignatureCheck::kWrongKey;
  const std::uint32_t stream =
      (std::uint32_t{f.system_id} << 16) | (std::uint32_t{f.component_id} << 8) | f.link_id;
  const auto last = last_timestamp_.find(stream);
  if (last == last_timestamp_.end() ? f.timestamp < oldest_timestamp_
                                    : f.timestamp <= last->second) {
    return SignatureCheck::kReplayed;
  }
  last_timestamp_[stream] = f.timestamp;
  return SignatureCheck::kValid;
}

void Parser::Feed(const std::uint8_t* data, std::size_t size) {
  buffer_.insert(buffer_.end(), data, data + size);
  std::size_t at = 0;
  while (true) {
    while (at < buffer_.size() && buffer_[at] != kStxV2) ++at;
    if (buffer_.size() - at < kHeaderSize) break;
    const std::size_t length = buffer_[at + 1];
    const bool signed_frame = buffer_[at + 2] & 0x01;
    const std::size_t total =
        kHeaderSize + length + kChecksumSize + (signed_frame ? kSignatureSize : 0);
    if (buffer_.size() - at < total) break;
    const std::uint32_t id = buffer_[at + 7] | (buffer_[at + 8] << 8) | (buffer_[at + 9] << 16);
    const auto extra = CrcExtra(id);
    std::uint16_t crc = Crc(buffer_.data() + at + 1, kHeaderSize - 1 + length);
    if (extra) crc = Crc(&*extra, 1, crc);
    const std::size_t crc_at = at + kHeaderSize + length;
    const std::uint16_t got = buffer_[crc_at] | (buffer_[crc_at + 1] << 8);
    if (!extra || crc != got) {
      ++bad_crc_;
      ++at;  // resynchronise on the next STX
      continue;
    }
    Frame f;
    f.sequence = buffer_[at + 4];
    f.system_id = buffer_[at + 5];
    f.component_id = buffer_[at + 6];
    f.message_id = id;
    f.payload.assign(buffer_.begin() + static_cast<std::ptrdiff_t>(at + kHeaderSize),
                     buffer_.begin() + static_cast<std::ptrdiff_t>(crc_at));
    f.payload.resize(std::max(f.payload.size(), FullLength(id)), 0);  // undo the truncation
    if (signed_frame) {
      f.is_signed = true;
      f.link_id = buffer_[crc_at + kChecksumSize];
      f.timestamp = ReadTimestamp(buffer_.data() + crc_at + kChecksumSize + 1);
    }
    f.signature = Check(buffer_.data() + at, total, f);
    ready_.push_back(std::move(f));
    at += total;
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(at));
}

std::optional<Frame> Parser::Next() {
  if (ready_.empty()) return std::nullopt;
  Frame f = std::move(ready_.front());
  ready_.pop_front();
  return f;
}

std::vector<std::uint8_t> Pack(const MissionCount& m) {
  Writer w(FullLength(kMissionCount));
  w.Put(0, m.count);
  w.Put(2, m.target_system);
  w.Put(3, m.target_component);
  w.Put(4, m.mission_type);
  return w.Take();
}

std::vector<std::uint8_t> Pack(const MissionRequest& m) {
  Writer w(FullLength(kMissionRequestInt));
  w.Put(0, m.seq);
  w.Put(2, m.target_system);
  w.Put(3, m.target_component);
  w.Put(4, m.mission_type);
  return w.Take();
}

std::vector<std::uint8_t> Pack(const MissionItemInt& m) {
  Writer w(FullLength(kMissionItemInt));
  for (std::size_t i = 0; i < 4; ++i) w.Put(4 * i, m.params[i]);
  w.Put(16, m.x);
  w.Put(20, m.y);
  w.Put(24, m.z);
  w.Put(28, m.seq);
  w.Put(30, m.command);
  w.Put(32, m.target_system);
  w.Put(33, m.target_component);
  w.Put(34, m.frame);
  w.Put(35, m.current);
  w.Put(36, m.autocontinue);
  w.Put(37, m.mission_type);
  return w.Take();
}

std::vector<std::uint8_t> Pack(const MissionAck& m) {
  Writer w(FullLength(kMissionAck));
  w.Put(0, m.target_system);
  w.Put(1, m.target_component);
  w.Put(2, m.type);
  w.Put(3, m.mission_type);
  return w.Take();
}

MissionCount UnpackMissionCount(const std::vector<std::uint8_t>& p) {
  return {Get<std::uint16_t>(p, 0), Get<std::uint8_t>(p, 2), Get<std::uint8_t>(p, 3),
          Get<std::uint8_t>(p, 4)};
}

MissionRequest UnpackMissionRequest(const std::vector<std::uint8_t>& p) {
  return {Get<std::uint16_t>(p, 0), Get<std::uint8_t>(p, 2), Get<std::uint8_t>(p, 3),
          Get<std::uint8_t>(p, 4)};
}

MissionItemInt UnpackMissionItemInt(const std::vector<std::uint8_t>& p) {
  MissionItemInt m;
  for (std::size_t i = 0; i < 4; ++i) m.params[i] = Get<float>(p, 4 * i);
  m.x = Get<std::int32_t>(p, 16);
  m.y = Get<std::int32_t>(p, 20);
  m.z = Get<float>(p, 24);
  m.seq = Get<std::uint16_t>(p, 28);
  m.command = Get<std::uint16_t>(p, 30);
  m.target_system = Get<std::uint8_t>(p, 32);
  m.target_component = Get<std::uint8_t>(p, 33);
  m.frame = Get<std::uint8_t>(p, 34);
  m.current = Get<std::uint8_t>(p, 35);
  m.autocontinue = Get<std::uint8_t>(p, 36);
  m.mission_type = Get<std::uint8_t>(p, 37);
  return m;
}

MissionAck UnpackMissionAck(const std::vector<std::uint8_t>& p) {
  return {Get<std::uint8_t>(p, 0), Get<std::uint8_t>(p, 1), Get<std::uint8_t>(p, 2),
          Get<std::uint8_t>(p, 3)};
}

}  // namespace flue::io::mavlink
