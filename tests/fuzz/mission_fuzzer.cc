// The mission upload's state machine against a scripted vehicle: the input is
// what the vehicle does, one step per reply flue waits for (a request for any
// item, an ACK of any result, a HEARTBEAT, another system's frame, garbage,
// silence, signed or not). Whatever it does, the upload ends, and it reports
// success only after every item was requested and MAV_MISSION_ACCEPTED came.

#include <set>

#include "io/mavlink.h"
#include "io/mission_upload.h"
#include "tests/fuzz/fuzz_files.h"

namespace mavlink = flue::io::mavlink;

namespace {

class ScriptedVehicle : public flue::io::MavlinkLink {
 public:
  ScriptedVehicle(const std::uint8_t* data, std::size_t size, const mavlink::Signing* signing)
      : data_(data), size_(size), signing_(signing) {}

  void Send(const std::vector<std::uint8_t>& bytes) override {
    parser_.Feed(bytes.data(), bytes.size());
    while (const auto f = parser_.Next()) {
      flue::fuzz::Require(f->system_id == 255 && f->component_id == 190, "flue's own ids");
      flue::fuzz::Require(
          f->message_id == mavlink::kMissionCount || f->message_id == mavlink::kMissionItemInt,
          "flue sends only MISSION_COUNT and MISSION_ITEM_INT");
      flue::fuzz::Require(f->is_signed == (signing_ != nullptr), "signed exactly with a key");
      if (f->message_id == mavlink::kMissionItemInt) {
        const auto item = mavlink::UnpackMissionItemInt(f->payload);
        flue::fuzz::Require(asked_.count(item.seq) > 0, "only items asked for are sent");
      }
    }
  }

  std::vector<std::uint8_t> Receive(std::chrono::milliseconds) override {
    if (at_ >= size_) return {};  // silence: flue's timeout passed
    const std::uint8_t step = Byte();
    mavlink::Frame f;
    f.system_id = 1;
    f.component_id = 1;
    f.sequence = sequence_++;
    switch (step % 8) {
      case 0:
        return {};
      case 1:
      case 2: {  // MISSION_REQUEST_INT or MISSION_REQUEST for item seq
        mavlink::MissionRequest r{static_cast<std::uint16_t>(Byte() % 8), 255, 190,
                                  static_cast<std::uint8_t>(step & 0x80 ? 1 : 0)};
        asked_.insert(r.seq);
        f.message_id = step % 8 == 1 ? mavlink::kMissionRequestInt : mavlink::kMissionRequest;
        f.payload = mavlink::Pack(r);
        break;
      }
      case 3: {  // MISSION_ACK with a result
        mavlink::MissionAck a{255, 190, static_cast<std::uint8_t>(Byte() % 3),
                              static_cast<std::uint8_t>(step & 0x80 ? 1 : 0)};
        // Ever sent, not "sent last": raw bytes can hold a frame back (a bogus
        // length swallows what follows until the CRC fails), so a reply may
        // reach flue steps later, as on a real link.
        accepted_ |= a.type == mavlink::kMissionAccepted && a.mission_type == 0;
        f.message_id = mavlink::kMissionAck;
        f.payload = mavlink::Pack(a);
        break;
      }
      case 4:
        f.message_id = mavlink::kHeartbeat;
        f.payload.assign(9, 0);
        break;
      case 5:  // a request from another system
        f.system_id = 2;
        f.message_id = mavlink::kMissionRequestInt;
        f.payload = mavlink::Pack(mavlink::MissionRequest{0, 255, 190, 0});
        break;
      default: {  // raw bytes
        std::vector<std::uint8_t> raw;
        for (int n = Byte() % 32; n > 0 && at_ < size_; --n) raw.push_back(Byte());
        return raw.empty() ? std::vector<std::uint8_t>{0} : raw;
      }
    }
    const bool sign = signing_ && !(step & 0x40);
    return sign ? mavlink::EncodeSigned(f, *signing_, ++timestamp_) : mavlink::Encode(f);
  }

  bool accepted() const { return accepted_; }
  const std::set<std::uint16_t>& asked() const { return asked_; }

 private:
  std::uint8_t Byte() { return at_ < size_ ? data_[at_++] : 0; }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
  const mavlink::Signing* signing_;
  mavlink::Parser parser_;
  std::set<std::uint16_t> asked_;
  std::uint8_t sequence_ = 0;
  std::uint64_t timestamp_ = mavlink::SigningTimestamp(std::chrono::system_clock::now());
  bool accepted_ = false;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  // First byte: items (1 to 8), signing on, retries (0 to 3).
  const std::size_t items = 1 + (data[0] & 7);
  mavlink::Signing signing;
  signing.key[0] = 42;
  const bool with_signing = data[0] & 8;
  flue::io::Mission mission;
  mission.items.resize(items);
  flue::io::UploadOptions options;
  options.timeout = std::chrono::milliseconds(10);
  options.retries = (data[0] >> 4) & 3;
  options.max_unproductive = 1 + ((data[0] >> 6) & 3) * 10;
  if (with_signing) options.signing = signing;
  ScriptedVehicle vehicle(data + 1, size - 1, with_signing ? &signing : nullptr);
  flue::fuzz::ExpectOnlyFlueErrors([&] {
    const flue::io::UploadSummary s = flue::io::UploadMission(mission, vehicle, options);
    flue::fuzz::Require(vehicle.accepted(),
                        "success only when the vehicle sent MAV_MISSION_ACCEPTED");
    flue::fuzz::Require(vehicle.asked().size() >= items && s.items == items,
                        "success only after every item was requested");
  });
  return 0;
}
