#include "io/mavlink.h"

#include <gtest/gtest.h>

#include "io/error.h"
#include "tests/support/flight_fixture.h"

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

// node-mavlink 2.3.0's MavLinkPacketSignature.key("flue test key"): SHA-256 of
// the passphrase, as Mission Planner derives keys.
constexpr const char* kTestKeyHex =
    "d0509ad933e5a572f3b7dae206a1f9856172bed22ba3ea8d5d850d0d6debb000";

SigningKey TestKey() {
  testing::TempDir dir;
  testing::WriteFile(dir / "key.hex", std::string(kTestKeyHex) + "\n");
  return ReadSigningKey(dir / "key.hex");
}

// A signed frame as node-mavlink 2.3.0 signs it (protocol.sign, link id 5,
// timestamp 123456789012): incompat flag 0x01 inside the CRC, then link id,
// 48-bit timestamp and the first 6 bytes of SHA-256(key + frame).
TEST(MavlinkSigning, SignatureMatchesNodeMavlink) {
  const Signing signing{TestKey(), 5};
  EXPECT_EQ(Hex(EncodeSigned(FromVehicle(7, kMissionCount, Pack(MissionCount{3, 1, 1, 0})), signing,
                             123456789012)),
            "fd0401000701012c0000030001018fbf05141a99be1c000531b2462823");
}

TEST(MavlinkSigning, ParserTellsValidUnsignedWrongKeyAndReplayedFrames) {
  const SigningKey key = TestKey();
  SigningKey other = key;
  other[0] ^= 1;
  const Frame count = FromVehicle(1, kMissionCount, Pack(MissionCount{3, 1, 1, 0}));
  std::vector<std::uint8_t> stream;
  for (const auto& bytes :
       {EncodeSigned(count, {key, 2}, 1000), Encode(count), EncodeSigned(count, {other, 2}, 1001),
        EncodeSigned(count, {key, 2}, 1000) /* same timestamp again */,
        EncodeSigned(count, {key, 3}, 10) /* another link */,
        EncodeSigned(count, {key, 2}, 1002)}) {
    stream.insert(stream.end(), bytes.begin(), bytes.end());
  }
  Parser parser;
  parser.SetSigningKey(key);
  parser.Feed(stream.data(), stream.size());
  std::vector<SignatureCheck> checks;
  while (const auto f = parser.Next()) {
    checks.push_back(f->signature);
    EXPECT_EQ(UnpackMissionCount(f->payload).count, 3);
  }
  EXPECT_EQ(checks,
            (std::vector<SignatureCheck>{SignatureCheck::kValid, SignatureCheck::kUnsigned,
                                         SignatureCheck::kWrongKey, SignatureCheck::kReplayed,
                                         SignatureCheck::kValid, SignatureCheck::kValid}));
  // A flipped signature bit, and a stream first heard with a timestamp older
  // than the limit (the spec's one-minute rule).
  std::vector<std::uint8_t> flipped = EncodeSigned(count, {key, 2}, 2000);
  flipped.back() ^= 0x10;
  const std::vector<std::uint8_t> old = EncodeSigned(count, {key, 9}, 499);
  Parser strict;
  strict.SetSigningKey(key, 500);
  strict.Feed(flipped.data(), flipped.size());
  strict.Feed(old.data(), old.size());
  EXPECT_EQ(strict.Next()->signature, SignatureCheck::kWrongKey);
  EXPECT_EQ(strict.Next()->signature, SignatureCheck::kReplayed);
  // Without a key nothing is checked, but a signed frame still parses.
  Parser plain;
  plain.Feed(flipped.data(), flipped.size());
  const auto f = plain.Next();
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->is_signed);
  EXPECT_EQ(f->link_id, 2);
  EXPECT_EQ(f->timestamp, 2000u);
  EXPECT_EQ(f->signature, SignatureCheck::kUnchecked);
}

TEST(MavlinkSigning, KeyFilesHexRawOrPassphrase) {
  testing::TempDir dir;
  const SigningKey key = TestKey();
  testing::WriteFile(dir / "pass.txt", "flue test key\n");  // a passphrase, hashed
  EXPECT_EQ(ReadSigningKey(dir / "pass.txt"), key);
  testing::WriteFile(dir / "raw.bin", std::string(key.begin(), key.end()));
  EXPECT_EQ(ReadSigningKey(dir / "raw.bin"), key);
  testing::WriteFile(dir / "upper.hex",
                     "  D0509AD933E5A572F3B7DAE206A1F9856172BED22BA3EA8D5D850D0D6DEBB000\r\n");
  EXPECT_EQ(ReadSigningKey(dir / "upper.hex"), key);
  for (const char* bad : {"", "\n", "two\nlines\n"}) {
    testing::WriteFile(dir / "bad.txt", bad);
    try {
      ReadSigningKey(dir / "bad.txt");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.txt"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ReadSigningKey(dir / "missing.key"), InputError);
}

TEST(MavlinkSigning, TimestampCountsTenMicrosecondsSince2015) {
  using std::chrono::system_clock;
  EXPECT_EQ(SigningTimestamp(system_clock::from_time_t(1420070400)), 0u);
  EXPECT_EQ(SigningTimestamp(system_clock::from_time_t(1420070401)), 100000u);
  EXPECT_EQ(SigningTimestamp(system_clock::from_time_t(1000)), 0u);  // before 2015
}

}  // namespace
}  // namespace flue::io::mavlink
