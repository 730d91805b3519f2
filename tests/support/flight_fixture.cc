#include "tests/support/flight_fixture.h"

#include <array>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "io/pose_file.h"
#include "simulation/simulator.h"

namespace flue::io::testing {

namespace fs = std::filesystem;

TempDir::TempDir() {
  std::random_device rd;
  path_ = fs::temp_directory_path() / ("flue-test-" + std::to_string(rd()) + std::to_string(rd()));
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void WriteFile(const std::string& path, const std::string& content) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << content;
  ASSERT_TRUE(out.good()) << path;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void ReplaceInFile(const std::string& path, const std::string& from, const std::string& to) {
  std::string content = ReadFile(path);
  const std::size_t at = content.find(from);
  ASSERT_NE(at, std::string::npos) << "'" << from << "' not in " << path;
  content.replace(at, from.size(), to);
  WriteFile(path, content);
}

void CopyTinyFlight(const fs::path& dir) {
  static TempDir* source = [] {
    auto* temp = new TempDir();  // lives until the process ends
    sim::SimulateOptions options;
    options.preset = "mockup";
    options.out_dir = (temp->path() / "flight").string();
    options.frames = 8;
    options.width = 96;
    options.height = 60;
    options.mesh_spacing_m = 0;
    sim::Simulate(options);
    return temp;
  }();
  fs::copy(source->path() / "flight", dir, fs::copy_options::recursive);
}

std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> Snapshot(const fs::path& dir) {
  std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::uintmax_t size = entry.is_regular_file() ? entry.file_size() : 0;
    files[entry.path().string()] = {size, entry.last_write_time()};
  }
  return files;
}

SimulatedFlight SimulateMockup(const std::string& dir, int width, int height, int frames,
                               const std::string& poses_path, bool led) {
  sim::SimulateOptions s;
  s.led = led;
  s.out_dir = dir;
  s.frames = frames;
  s.width = width;
  s.height = height;
  s.mesh_spacing_m = 0;
  sim::Simulate(s);
  DatasetOptions d;
  d.root = dir;
  d.poses_path = poses_path;
  return {dir, LoadDataset(d), ReadPoseFile(dir + "/ground_truth/trajectory.csv")};
}

CommandResult RunShell(const std::string& command, const TempDir& temp) {
  const std::string err_file = temp / "stderr.txt";
  CommandResult r;
  FILE* pipe = popen((command + " 2>" + err_file).c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer;
  while (const std::size_t n = fread(buffer.data(), 1, buffer.size(), pipe))
    r.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = ReadFile(err_file);
  return r;
}

}  // namespace flue::io::testing
