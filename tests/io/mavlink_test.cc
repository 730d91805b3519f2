#include "io/mavlink.h"

#include <gtest/gtest.h>

namespace flue::io::mavlink {
namespace {

std::string Hex(const std::vector<std::uint8_t>& bytes) {
  static const char* kDigits = "0123456789abcdef";
  std::string out;
  for (const std::uint8_t b : bytes) out += {kDigits[b >> 4], kDigits[b & 15]};
  return out;
}

Frame FromVehicle(std::uint8_t seq, std::uint32_t id, std::vector<std::uint8_t> payload) {
  Frame f;
  f.sequence = seq;
  f.system_id = 1;
  f.component_id = 1;
  f.message_id = id;
  f.payload = std::move(payload);
  return f;
}

// Golden frames serialised by node-mavlink 2.3.0 (an independent implementation)
// from the same field values: CRC_EXTRA, field order and trailing-zero truncation.
TEST(Mavlink, EncodingMatchesNodeMavlink) {
  EXPECT_EQ(Hex(Encode(FromVehicle(7, kMissionCount, Pack(MissionCount{3, 1, 1, 0})))),
            "fd0400000701012c00000300010122ba");
  EXPECT_EQ(Hex(Encode(FromVehicle(8, kMissionRequestInt, Pack(MissionRequest{2, 255, 190, 0})))),
            "fd0400000801013300000200ffbe29ef");
  EXPECT_EQ(Hex(Encode(FromVehicle(9, kMissionRequest, Pack(MissionRequest{2, 255, 190, 0})))),
            "fd0400000901012800000200ffbebc44");
  EXPECT_EQ(
      Hex(Encode(FromVehicle(10, kMissionAck, Pack(MissionAck{255, 190, kMissionNoSpace, 0})))),
      "fd0300000a01012f0000ffbe041288");
  MissionItemInt item;
  item.params = {5, 0.2f, 0, 111.5f};
  item.x = 514865000;
  item.y = 70434000;
  item.z = 3.5f;
  item.seq = 5;
  item.command = 16;
  item.frame = 3;
  EXPECT_EQ(Hex(Encode(FromVehicle(11, kMissionItemInt, Pack(item)))),
            "fd2500000b01014900000000a040cdcc4c3e000000000000df426837b01ed0bc3204000060400500100001"
            "010300011bb9");
}

TEST(Mavlink, ParserRoundTripsThroughGarbageSplitsAndBadCrc) {
  MissionItemInt item;
  item.params = {1, 2, 3, 4};
  item.x = -123456789;
  item.y = 987654321;
  item.z = -7.25f;
  item.seq = 42;
  item.command = 115;
  item.frame = 2;
  const std::vector<std::uint8_t> good = Encode(FromVehicle(1, kMissionItemInt, Pack(item)));
  std::vector<std::uint8_t> corrupt = good;
  corrupt[12] ^= 0x55;
  std::vector<std::uint8_t> stream = {0x00, 0xfd, 0x13};  // noise, a stray STX
  stream.insert(stream.end(), corrupt.begin(), corrupt.end());
  stream.insert(stream.end(), good.begin(), good.end());
  Parser parser;
  parser.Feed(stream.data(), 7);  // split anywhere
  parser.Feed(stream.data() + 7, stream.size() - 7);
  const auto frame = parser.Next();
  ASSERT_TRUE(frame);
  EXPECT_FALSE(parser.Next());
  EXPECT_GE(parser.bad_crc(), 1u);
  EXPECT_EQ(frame->message_id, kMissionItemInt);
  const MissionItemInt back = UnpackMissionItemInt(frame->payload);
  EXPECT_EQ(back.params, item.params);
  EXPECT_EQ(back.x, item.x);
  EXPECT_EQ(back.y, item.y);
  EXPECT_EQ(back.z, item.z);
  EXPECT_EQ(back.seq, 42);
  EXPECT_EQ(back.command, 115);
  EXPECT_EQ(back.mission_type, 0);  // truncated on the wire, zero again here
}

TEST(Mavlink, ResultNames) {
  EXPECT_EQ(MissionResultName(kMissionNoSpace), "MAV_MISSION_NO_SPACE");
  EXPECT_EQ(MissionResultName(kMissionAccepted), "MAV_MISSION_ACCEPTED");
  EXPECT_EQ(MissionResultName(99), "MAV_MISSION_RESULT 99");
}

}  // namespace
}  // namespace flue::io::mavlink
