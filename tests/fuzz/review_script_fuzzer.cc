// flue-review's --script language: every line parsed as a session reads it.

#include <sstream>

#include "app/review/script.h"
#include "tests/fuzz/fuzz_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  flue::fuzz::ExpectOnlyFlueErrors([&] {
    flue::review::ScriptReader reader("fuzz.txt", in);
    std::size_t commands = 0;
    while (true) {
      try {
        if (!reader.Next()) break;
        ++commands;
      } catch (const flue::review::ScriptError&) {
        // A bad line stops a session where it is reached; the reader goes on.
      }
      flue::fuzz::Require(commands <= size, "at most one command a byte");
    }
  });
  return 0;
}
