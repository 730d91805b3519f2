// Mission upload of 100 items over loopback UDP to the node-mavlink fake vehicle
// with 20 % of packets lost each way and 10 % duplicated. Goal (missions issue):
// < 3 s. Peer in the same run: the same upload without loss. The vehicle's own
// re-request timeout is a property of the vehicle, flue's timeout an option: several
// pairs are shown.
//
//   build/tests/bench/flue_bench_upload   (needs scripts/setup.sh's node-mavlink)

#include <cstdio>
#include <string>
#include <vector>

#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include "io/mission_upload.h"

extern char** environ;

namespace {

int FreeUdpPort() {
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  socklen_t len = sizeof(a);
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(s);
  return ntohs(a.sin_port);
}

double Upload(const std::string& drop, const std::string& retry_ms, int gcs_timeout_ms) {
  const int port = FreeUdpPort();
  std::vector<std::string> args = {
      "node", FLUE_FAKE_VEHICLE, "--port", std::to_string(port), "--out",  "/dev/null", "--drop",
      drop,   "--dup",           "0.1",    "--retry-ms",         retry_ms, "--seed",    "7"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int fds[2];
  if (::pipe(fds) != 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  pid_t pid = -1;
  if (posix_spawnp(&pid, "node", &actions, nullptr, argv.data(), environ) != 0) return -1;
  ::close(fds[1]);
  char ready[8];
  if (::read(fds[0], ready, sizeof(ready)) <= 0) return -1;
  flue::io::Mission mission;
  for (int i = 0; i < 100; ++i) {
    flue::io::MissionItem item;
    item.latitude_deg = 51.4865 + 1e-6 * i;
    item.longitude_deg = 7.0434;
    item.altitude_m = static_cast<float>(i) * 0.1f;
    mission.items.push_back(item);
  }
  flue::io::UploadOptions options;
  options.timeout = std::chrono::milliseconds(gcs_timeout_ms);
  double seconds = -1;
  try {
    const auto link = flue::io::OpenMavlinkLink("udp:127.0.0.1:" + std::to_string(port));
    seconds = flue::io::UploadMission(mission, *link, options).seconds;
  } catch (const std::exception& e) {
    std::printf("upload failed: %s\n", e.what());
  }
  ::kill(pid, SIGTERM);
  ::waitpid(pid, nullptr, 0);
  return seconds;
}

}  // namespace

int main() {
  const double lossless = Upload("0", "100", 250);
  bool met = false;
  // (vehicle re-request, flue's timeout): whichever side notices a loss first re-sends.
  for (const auto& [retry, timeout] :
       {std::pair{"100", 250}, std::pair{"100", 50}, std::pair{"50", 250}}) {
    const double lossy = Upload("0.2", retry, timeout);
    met = met || (lossy >= 0 && lossy < 3);
    std::printf(
        "100 items, 20 %% loss, vehicle re-request %s ms, flue timeout %d ms: %.2f s (goal < 3 s: "
        "%s); "
        "lossless %.3f s, ratio %.1fx\n",
        retry, timeout, lossy, lossy >= 0 && lossy < 3 ? "met" : "MISSED", lossless,
        lossy / lossless);
  }
  return met ? 0 : 1;
}
