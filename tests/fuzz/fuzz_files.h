#pragma once

// What the harnesses share: flue's readers take paths, so each input is written
// to files in one scratch folder per fuzzing process; and a harness aborts on
// any exception that is not flue's (a library's error on a user's file must
// become flue::Error), so libFuzzer records the input.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "io/error.h"

namespace flue::fuzz {

// A folder under $TMPDIR (or /tmp) that lives as long as the process.
class Scratch {
 public:
  Scratch() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/flue_fuzz_XXXXXX";
    if (!::mkdtemp(pattern.data())) std::abort();
    root_ = pattern;
  }
  ~Scratch() {
    std::error_code ignored;
    std::filesystem::remove_all(root_, ignored);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;

  // Writes `size` bytes to root/name (folders made); returns the path.
  std::string Write(const std::string& name, const std::uint8_t* data, std::size_t size) const {
    const std::filesystem::path path = root_ / name;
    std::filesystem::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) std::abort();
    return path.string();
  }
  std::string Write(const std::string& name, const std::string& text) const {
    return Write(name, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  }
  void Remove(const std::string& name) const {
    std::error_code ignored;
    std::filesystem::remove(root_ / name, ignored);
  }
  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;
};

// The input cut at each `separator` byte into at most `parts` pieces (the last
// keeps the rest): one input holds several files.
inline std::vector<std::string> Split(const std::uint8_t* data, std::size_t size, int parts,
                                      std::uint8_t separator = 0) {
  std::vector<std::string> out(1);
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == separator && static_cast<int>(out.size()) < parts) {
      out.emplace_back();
    } else {
      out.back().push_back(static_cast<char>(data[i]));
    }
  }
  return out;
}

// Runs `body`; flue::Error is the expected way to refuse an input, anything
// else (std::bad_alloc, std::out_of_range, a library's exception) a finding.
template <typename Body>
void ExpectOnlyFlueErrors(const Body& body) {
  try {
    body();
  } catch (const flue::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flue fuzz: exception that is not flue::Error: %s\n", e.what());
    std::abort();
  }
}

// An invariant a successful read must keep; aborts (a finding) when broken.
inline void Require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "flue fuzz: broken invariant: %s\n", what);
    std::abort();
  }
}

}  // namespace flue::fuzz
