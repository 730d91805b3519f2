// The corpus replay: a libFuzzer harness linked without libFuzzer (the normal
// gcc build, FLUE_FUZZ=OFF), run once on every input of the files and folders
// named on the command line, in name order. A harness aborts on a broken
// invariant or an exception that is not flue::Error, so a reader that regresses
// on a committed input kills this process: ctest (FuzzReplay.NAME) fails, and
// the input is named on stderr before the signal ends the run.
//
//   NAME_replay tests/fuzz/corpus/NAME [MORE_FILES_OR_FOLDERS...]

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
// Optional in a harness, as in libFuzzer.
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace {

// The input being run, for the signal handler (which may only write(2)).
const char* current_input = nullptr;

void WriteStderr(const char* text) {
  const ssize_t ignored = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

extern "C" void OnFatalSignal(int sig) {
  WriteStderr("replay: input ");
  WriteStderr(current_input ? current_input : "(none)");
  WriteStderr(" killed the harness: ");
  WriteStderr(strsignal(sig));
  WriteStderr("\n");
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// The regular files among `args`, each folder's (recursively) in name order;
// empty with a message when an argument is missing.
bool CollectInputs(int argc, char** argv, std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg = argv[i];
    std::error_code ec;
    if (fs::is_regular_file(arg, ec)) {
      inputs.push_back(arg.string());
    } else if (fs::is_directory(arg, ec)) {
      std::vector<std::string> found;
      for (const auto& entry : fs::recursive_directory_iterator(arg, ec)) {
        if (entry.is_regular_file()) found.push_back(entry.path().string());
      }
      if (ec) {
        std::fprintf(stderr, "replay: %s: %s\n", argv[i], ec.message().c_str());
        return false;
      }
      std::sort(found.begin(), found.end());
      inputs.insert(inputs.end(), found.begin(), found.end());
    } else {
      std::fprintf(stderr, "replay: %s: no such file or folder\n", argv[i]);
      return false;
    }
  }
  return true;
}

bool ReadAll(const std::string& path, std::vector<std::uint8_t>& bytes) {
  std::ifstream in(path, std::ios::binary);
  bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CORPUS_FOLDER_OR_FILE...\n", argv[0]);
    return 2;
  }
  std::vector<std::string> inputs;
  if (!CollectInputs(argc, argv, inputs)) return 2;
  // An empty corpus would make the test pass whatever the reader does.
  if (inputs.empty()) {
    std::fprintf(stderr, "replay: no inputs in the arguments given\n");
    return 2;
  }
  for (const int sig : {SIGABRT, SIGSEGV, SIGFPE, SIGBUS, SIGILL}) std::signal(sig, OnFatalSignal);
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);

  std::size_t bytes_total = 0;
  std::vector<std::uint8_t> bytes;
  for (const std::string& path : inputs) {
    if (!ReadAll(path, bytes)) {
      std::fprintf(stderr, "replay: cannot read %s\n", path.c_str());
      return 2;
    }
    current_input = path.c_str();
    // libFuzzer never passes a null pointer, not even for an empty input.
    const std::uint8_t empty = 0;
    LLVMFuzzerTestOneInput(bytes.empty() ? &empty : bytes.data(), bytes.size());
    current_input = nullptr;
    bytes_total += bytes.size();
  }
  std::printf("replay: %zu inputs (%zu bytes) ran without a finding\n", inputs.size(), bytes_total);
  return 0;
}
