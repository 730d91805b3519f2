#pragma once

// Test helpers: a temporary folder removed at the end, small files, and a tiny
// clean flight made by flue's simulator (generated once per process,
// copied per test so each test may break its copy).

#include <filesystem>
#include <map>
#include <string>

#include "io/dataset.h"
#include "io/trajectory.h"

namespace flue::io::testing {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

void WriteFile(const std::string& path, const std::string& content);
std::string ReadFile(const std::string& path);
// Replaces the first occurrence of `from` in a file; fails the test if absent.
void ReplaceInFile(const std::string& path, const std::string& from, const std::string& to);

// Copies the tiny clean flight (8 stereo pairs, 96x60 px) to `dir`.
void CopyTinyFlight(const std::filesystem::path& dir);

// A mock-up flight simulated into `dir` (no ground-truth mesh), loaded, with its
// true trajectory. `frames` 0: the whole helix. `poses_path` as DatasetOptions;
// `led` false lights the wall uniformly.
struct SimulatedFlight {
  std::string root;
  Dataset flight;
  Trajectory truth;
};
SimulatedFlight SimulateMockup(const std::string& dir, int width, int height, int frames = 0,
                               const std::string& poses_path = "", bool led = true);

// A shell command's exit code, stdout and stderr (stderr through a file in
// `temp`). The command is quoted for the shell already: test-controlled paths.
struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
CommandResult RunShell(const std::string& command, const TempDir& temp);

// Every file below `dir` with its size and modification time: equal snapshots
// before and after mean nothing was written.
std::map<std::string, std::pair<std::uintmax_t, std::filesystem::file_time_type>> Snapshot(
    const std::filesystem::path& dir);

}  // namespace flue::io::testing
