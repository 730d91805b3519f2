// Mission upload against a fake vehicle written with node-mavlink (an
// independent MAVLink implementation), over loopback UDP with packets lost and
// duplicated on purpose.

#include "io/mission_upload.h"

#include <filesystem>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <poll.h>
#include <stdlib.h>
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

TEST(MissionUpload, BadAddressesAreNamed) {
  EXPECT_THROW(OpenMavlinkLink("tcp:1.2.3.4:5"), InputError);
  EXPECT_THROW(OpenMavlinkLink("udp:localhost"), InputError);
  EXPECT_THROW(OpenMavlinkLink("serial:/dev/ttyACM0:fast"), InputError);
  EXPECT_THROW(OpenMavlinkLink("serial:/nonexistent/tty:57600"), IoError);
}

}  // namespace
}  // namespace flue::io
