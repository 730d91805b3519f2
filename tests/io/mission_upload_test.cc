// Mission upload against a fake vehicle written with node-mavlink (an
// independent MAVLink implementation), over loopback UDP with packets lost and
// duplicated on purpose.

#include "io/mission_upload.h"

#include <filesystem>

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <nlohmann/json.hpp>
#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <unistd.h>

#include "io/error.h"
#include "tests/support/fake_vehicle.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

namespace fs = std::filesystem;

Mission Items(int n) {
  Mission m;
  for (int i = 0; i < n; ++i) {
    MissionItem item;
    item.command = i % 5 == 0 ? kMavCmdConditionYaw : kMavCmdNavWaypoint;
    item.frame = i % 5 == 0 ? kMavFrameMission : kMavFrameGlobalRelativeAlt;
    item.params = {static_cast<float>(i), 0.2f, 0, static_cast<float>(3.5 * i)};
    item.latitude_deg = item.frame == kMavFrameMission ? 0 : 51.4865 + 1e-6 * i;
    item.longitude_deg = item.frame == kMavFrameMission ? 0 : 7.0434 - 1e-6 * i;
    item.altitude_m = item.frame == kMavFrameMission ? 0 : static_cast<float>(1 + 0.1 * i);
    m.items.push_back(item);
  }
  return m;
}

UploadOptions Fast() {
  UploadOptions o;
  o.timeout = std::chrono::milliseconds(250);
  return o;
}

void ExpectStored(const Mission& mission, const std::string& file) {
  ASSERT_TRUE(fs::exists(file)) << "the vehicle stored no mission";
  const auto stored = nlohmann::json::parse(testing::ReadFile(file));
  ASSERT_EQ(stored.size(), mission.items.size());
  for (std::size_t i = 0; i < mission.items.size(); ++i) {
    const MissionItem& m = mission.items[i];
    EXPECT_EQ(stored[i]["seq"], i);
    EXPECT_EQ(stored[i]["command"], m.command);
    EXPECT_EQ(stored[i]["frame"], m.frame);
    for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(stored[i]["params"][k].get<float>(), m.params[k]);
    EXPECT_EQ(stored[i]["x"].get<std::int64_t>(), std::llround(m.latitude_deg * 1e7));
    EXPECT_EQ(stored[i]["y"].get<std::int64_t>(), std::llround(m.longitude_deg * 1e7));
    EXPECT_FLOAT_EQ(stored[i]["z"].get<float>(), m.altitude_m);
  }
}

TEST(MissionUpload, SucceedsWithLossAndDuplicatesAndTheVehicleHoldsFluesItems) {
  if (!testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  testing::TempDir dir;
  for (const char* request : {"int", "legacy"}) {
    const std::string out = dir / (std::string(request) + ".json");
    testing::FakeVehicle vehicle(
        {"--drop", "0.2", "--dup", "0.1", "--request", request, "--seed", "3"}, out);
    ASSERT_TRUE(vehicle.ready());
    const Mission mission = Items(100);
    const auto link = OpenMavlinkLink(vehicle.address());
    const UploadSummary s = UploadMission(mission, *link, Fast());
    std::printf(
        "upload (%s requests), 100 items, 20 %% loss: %.2f s, %zu sent, %zu resent, %zu duplicate "
        "requests\n",
        request, s.seconds, s.messages_sent, s.resent, s.duplicate_requests);
    EXPECT_EQ(s.items, 100u);
    ExpectStored(mission, out);
  }
}

TEST(MissionUpload, SilentVehicleFailsAfterTheRetries) {
  if (!testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  testing::TempDir dir;
  testing::FakeVehicle vehicle({"--mode", "silent"}, dir / "x.json");
  ASSERT_TRUE(vehicle.ready());
  const auto link = OpenMavlinkLink(vehicle.address());
  UploadOptions o = Fast();
  o.timeout = std::chrono::milliseconds(50);
  o.retries = 3;
  try {
    UploadMission(Items(3), *link, o);
    FAIL() << "a silent vehicle cannot accept a mission";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("no answer from system 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("4 tries of 50 ms"), std::string::npos) << e.what();
  }
}

TEST(MissionUpload, RejectionIsReportedNeverUploaded) {
  if (!testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  testing::TempDir dir;
  testing::FakeVehicle vehicle({"--mode", "nack"}, dir / "x.json");
  ASSERT_TRUE(vehicle.ready());
  const auto link = OpenMavlinkLink(vehicle.address());
  try {
    UploadMission(Items(3), *link, Fast());
    FAIL() << "a NACK is not an upload";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("MAV_MISSION_NO_SPACE"), std::string::npos) << e.what();
  }
}

// Misbehaving vehicles end the upload: the message says why. (Before: a vehicle
// sending only HEARTBEATs restarted the wait forever, and one asking for item 0
// again and again reset the retries forever.)
std::string UploadError(const std::vector<std::string>& vehicle_args, const UploadOptions& o,
                        int items = 3) {
  testing::TempDir dir;
  testing::FakeVehicle vehicle(vehicle_args, dir / "x.json");
  EXPECT_TRUE(vehicle.ready());
  const auto link = OpenMavlinkLink(vehicle.address());
  try {
    UploadMission(Items(items), *link, o);
  } catch (const IoError& e) {
    EXPECT_FALSE(fs::exists(dir / "x.json")) << "the vehicle stored a mission";
    return e.what();
  }
  ADD_FAILURE() << "the upload succeeded";
  return {};
}

TEST(MissionUpload, HeartbeatsDoNotRestartTheWait) {
  if (!testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  UploadOptions o = Fast();  // 250 ms per reply; a HEARTBEAT every 20 ms
  o.retries = 2;
  o.max_unproductive = 1000;
  const std::string e = UploadError({"--mode", "heartbeat", "--heartbeat-ms", "20"}, o);
  EXPECT_NE(e.find("no answer from system 1"), std::string::npos) << e;
  EXPECT_NE(e.find("3 tries of 250 ms"), std::string::npos) << e;
  EXPECT_NE(e.find("HEARTBEAT(s)"), std::string::npos) << e;
  EXPECT_NE(e.find("nothing was uploaded"), std::string::npos) << e;
  // With the default limit a flood of them ends it sooner.
  o.max_unproductive = 10;
  const std::string flood = UploadError({"--mode", "heartbeat", "--heartbeat-ms", "5"}, o);
  EXPECT_NE(flood.find("10 messages in a row from system 1 brought no progress (the last: a "
                       "HEARTBEAT)"),
            std::string::npos)
      << flood;
}

TEST(MissionUpload, AVehicleAskingForItemZeroForeverIsStopped) {
  if (!testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  const std::string e = UploadError({"--mode", "loop0"}, Fast());
  EXPECT_NE(e.find("50 messages in a row from system 1 brought no progress (the last: a request "
                   "for item 0 again)"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("incomplete (it asked for 1 of 3 items)"), std::string::npos) << e;
}

TEST(MissionUpload, TheOverallDeadlineEndsASlowUpload) {
  if (!testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  UploadOptions o;  // 1.5 s per reply: each 300 ms reply comes in time, all ten do not
  o.deadline = std::chrono::milliseconds(1000);
  const auto start = std::chrono::steady_clock::now();
  const std::string e = UploadError({"--delay-ms", "300", "--retry-ms", "60000"}, o, 10);
  EXPECT_NE(e.find("not done within the deadline of 1 s"), std::string::npos) << e;
  EXPECT_NE(e.find("incomplete"), std::string::npos) << e;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
}

// MAVLink 2 signing against node-mavlink's MavLinkPacketSignature.
constexpr const char* kKeyHex = "00112233445566778899aabbccddeeff0123456789abcdef0123456789abcdef";
constexpr const char* kOtherKeyHex =
    "ffeeddccbbaa99887766554433221100fedcba9876543210fedcba9876543210";

mavlink::Signing SigningFrom(const char* hex) {
  testing::TempDir dir;
  testing::WriteFile(dir / "k", hex);
  return {mavlink::ReadSigningKey(dir / "k"), 0};
}

TEST(MissionUpload, SignedUploadIsAcceptedBySignedVehicle) {
  if (!testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  testing::TempDir dir;
  testing::FakeVehicle vehicle({"--signing-key", kKeyHex, "--drop", "0.1", "--seed", "5"},
                               dir / "x.json");
  ASSERT_TRUE(vehicle.ready());
  const Mission mission = Items(30);
  UploadOptions o = Fast();
  o.signing = SigningFrom(kKeyHex);
  const auto link = OpenMavlinkLink(vehicle.address());
  const UploadSummary s = UploadMission(mission, *link, o);
  // None refused either way (a duplicated datagram would be: a replay).
  EXPECT_EQ(s.refused, 0u);
  ExpectStored(mission, dir / "x.json");
  EXPECT_FALSE(fs::exists(dir / "x.json.refused.json"))
      << testing::ReadFile(dir / "x.json.refused.json");
}

TEST(MissionUpload, SignedVehicleRefusesUnsignedAndWronglySignedUploads) {
  if (!testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  for (const bool sign : {false, true}) {
    testing::TempDir dir;
    testing::FakeVehicle vehicle({"--signing-key", kKeyHex}, dir / "x.json");
    ASSERT_TRUE(vehicle.ready());
    UploadOptions o = Fast();
    o.timeout = std::chrono::milliseconds(100);
    o.retries = 2;
    if (sign) o.signing = SigningFrom(kOtherKeyHex);
    const auto link = OpenMavlinkLink(vehicle.address());
    try {
      UploadMission(Items(3), *link, o);
      ADD_FAILURE() << "a signed vehicle took an upload "
                    << (sign ? "with another key" : "unsigned");
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("no answer from system 1"), std::string::npos)
          << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "x.json"));
    const auto refused = nlohmann::json::parse(testing::ReadFile(dir / "x.json.refused.json"));
    EXPECT_EQ(refused[sign ? "wrongKey" : "unsigned"], 3) << refused;  // MISSION_COUNT, 3 tries
  }
}

TEST(MissionUpload, SignedUploadRefusesUnsignedOrWronglySignedReplies) {
  if (!testing::HaveNodeMavlink())
    GTEST_SKIP() << "node-mavlink not installed: run scripts/setup.sh";
  for (const char* reply_key : {"none", kOtherKeyHex}) {
    testing::TempDir dir;
    testing::FakeVehicle vehicle(
        {"--signing-key", kKeyHex, "--reply-key", reply_key, "--retry-ms", "60000"},
        dir / "x.json");
    ASSERT_TRUE(vehicle.ready());
    UploadOptions o = Fast();
    o.timeout = std::chrono::milliseconds(100);
    o.retries = 2;
    o.signing = SigningFrom(kKeyHex);
    const auto link = OpenMavlinkLink(vehicle.address());
    try {
      UploadMission(Items(3), *link, o);
      ADD_FAILURE() << "flue took replies signed with " << reply_key;
    } catch (const IoError& e) {
      const std::string what = e.what();
      EXPECT_NE(
          what.find(std::string("refused 3 frame(s) from system 1: 3 ") +
                    (reply_key == std::string("none") ? "unsigned" : "signed with another key")),
          std::string::npos)
          << what;
      EXPECT_NE(what.find("signing is on, so every reply must be signed with the same key"),
                std::string::npos)
          << what;
      EXPECT_NE(what.find("nothing was uploaded"), std::string::npos) << what;
    }
  }
}

// The serial link on a pseudo-terminal: raw bytes both ways, nothing translated.
TEST(MissionUpload, SerialLinkCarriesRawBytes) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string slave = ::ptsname(master);
  {
    const auto link = OpenMavlinkLink("serial:" + slave + ":57600");
    const std::vector<std::uint8_t> bytes = {0xfd, 0x0a, 0x0d, 0x00,
                                             0x11, 0x13, 0x7f};  // CR, LF, XON, XOFF
    link->Send(bytes);
    std::vector<std::uint8_t> got(16);
    pollfd p{master, POLLIN, 0};
    ASSERT_GT(::poll(&p, 1, 1000), 0);
    got.resize(static_cast<std::size_t>(::read(master, got.data(), got.size())));
    EXPECT_EQ(got, bytes);
    const std::uint8_t reply[] = {0x01, 0x0d, 0x0a};
    ASSERT_EQ(::write(master, reply, sizeof(reply)), 3);
    EXPECT_EQ(link->Receive(std::chrono::milliseconds(1000)),
              std::vector<std::uint8_t>(reply, reply + 3));
  }
  ::close(master);
}

// flue listens on no port: the link is a UDP socket connected to the vehicle's
// address, so datagrams from anywhere else never reach it.
TEST(MavlinkLink, UdpTakesDatagramsFromTheVehicleOnly) {
  const auto Bound = [] {
    const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    return s;
  };
  const int vehicle = Bound(), stranger = Bound();
  sockaddr_in at{};
  socklen_t length = sizeof(at);
  ASSERT_EQ(::getsockname(vehicle, reinterpret_cast<sockaddr*>(&at), &length), 0);
  const auto link = OpenMavlinkLink("udp:127.0.0.1:" + std::to_string(ntohs(at.sin_port)));
  link->Send({1, 2, 3});
  std::uint8_t buffer[16];
  sockaddr_in flue{};
  length = sizeof(flue);
  ASSERT_EQ(
      ::recvfrom(vehicle, buffer, sizeof(buffer), 0, reinterpret_cast<sockaddr*>(&flue), &length),
      3);
  const std::uint8_t from_stranger[] = {9}, from_vehicle[] = {7};
  ASSERT_EQ(::sendto(stranger, from_stranger, 1, 0, reinterpret_cast<sockaddr*>(&flue), length), 1);
  ASSERT_EQ(::sendto(vehicle, from_vehicle, 1, 0, reinterpret_cast<sockaddr*>(&flue), length), 1);
  EXPECT_EQ(link->Receive(std::chrono::milliseconds(500)), std::vector<std::uint8_t>{7});
  EXPECT_TRUE(link->Receive(std::chrono::milliseconds(50)).empty());
  ::close(vehicle);
  ::close(stranger);
}

TEST(MissionUpload, BadAddressesAreNamed) {
  EXPECT_THROW(OpenMavlinkLink("tcp:1.2.3.4:5"), InputError);
  EXPECT_THROW(OpenMavlinkLink("udp:localhost"), InputError);
  EXPECT_THROW(OpenMavlinkLink("serial:/dev/ttyACM0:fast"), InputError);
  EXPECT_THROW(OpenMavlinkLink("serial:/nonexistent/tty:57600"), IoError);
}

}  // namespace
}  // namespace flue::io
