#include "tests/support/fake_vehicle.h"

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace flue::io::testing {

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

}  // namespace

bool HaveNodeMavlink() {
  namespace fs = std::filesystem;
  if (fs::exists(fs::path(FLUE_FAKE_VEHICLE).parent_path() / "node_modules" / "node-mavlink"))
    return true;
  // The setup installs it: a missing interop peer fails the test (the caller's
  // skip then reads as a failure), unless the run says it may be missing.
  const char* allow = std::getenv("FLUE_ALLOW_MISSING_PEERS");
  if (allow == nullptr || std::string(allow) != "1")
    ADD_FAILURE() << "node-mavlink is not installed beside " << FLUE_FAKE_VEHICLE
                  << ": run scripts/setup.sh (FLUE_ALLOW_MISSING_PEERS=1 skips these tests)";
  return false;
}

FakeVehicle::FakeVehicle(const std::vector<std::string>& extra, const std::string& out)
    : port_(FreeUdpPort()) {
  std::vector<std::string> args = {
      "node", FLUE_FAKE_VEHICLE, "--port", std::to_string(port_), "--out", out};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  if (posix_spawnp(&pid_, "node", &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  // The script prints "ready" once it listens.
  char buffer[16] = {};
  ready_ = pid_ > 0 && ::read(pipe_fds[0], buffer, sizeof(buffer) - 1) > 0 &&
           std::string(buffer).find("ready") == 0;
  ::close(pipe_fds[0]);
}

FakeVehicle::~FakeVehicle() {
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    ::waitpid(pid_, nullptr, 0);
  }
}

}  // namespace flue::io::testing
