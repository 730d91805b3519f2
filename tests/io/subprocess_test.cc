#include "io/subprocess.h"

#include <chrono>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <signal.h>

#include "io/error.h"
#include "io/text_lines.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

using testing::TempDir;

TEST(Subprocess, LinesExitCodeAndLog) {
  TempDir dir;
  ProcessOptions p;
  p.argv = {"sh", "-c", "echo one; echo two >&2; printf 'three\\rfour'; exit 3"};
  p.log_path = dir / "run.log";
  std::vector<std::string> lines;
  const ProcessResult r = RunProcess(p, [&](std::string_view l) { lines.emplace_back(l); });
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(lines, (std::vector<std::string>{"one", "two", "three", "four"}));
  EXPECT_EQ(r.last_line, "four");
  EXPECT_EQ(ReadTextFile(p.log_path), "one\ntwo\nthree\rfour");
  // The log is appended to, as a resumed stage's is.
  RunProcess(p);
  EXPECT_EQ(ReadTextFile(p.log_path), "one\ntwo\nthree\rfourone\ntwo\nthree\rfour");
}

TEST(Subprocess, MissingProgramAndSignal) {
  ProcessOptions p;
  p.argv = {"no-such-program-flue"};
  try {
    RunProcess(p);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-program-flue: program not found"),
              std::string::npos)
        << e.what();
  }
  p.argv = {"sh", "-c", "kill -9 $$"};
  const ProcessResult r = RunProcess(p);
  EXPECT_EQ(r.signal, SIGKILL);
  EXPECT_EQ(r.exit_code, -1);
}

TEST(Subprocess, StoppingKillsTheWholeGroup) {
  TempDir dir;
  ProcessOptions p;
  // A child that starts a grandchild, as COLMAP's stages start threads and tools.
  p.argv = {"sh", "-c", "sleep 30 & echo $! > " + (dir / "pid") + "; echo started; wait"};
  p.grace_s = 1;
  bool started = false;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(RunProcess(
                   p, [&](std::string_view l) { started = started || l == "started"; },
                   [&] { return !started; }),
               Cancelled);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10);
  const pid_t grandchild = std::stoi(ReadTextFile(dir / "pid"));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  // Gone, or a zombie waiting for whoever adopted it to reap it.
  std::ifstream stat("/proc/" + std::to_string(grandchild) + "/stat");
  std::string pid, name, state;
  if (stat >> pid >> name >> state) {
    EXPECT_EQ(state, "Z") << "the grandchild still runs";
  }
}

}  // namespace
}  // namespace flue::io
