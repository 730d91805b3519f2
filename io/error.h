#pragma once

// flue's exception hierarchy. Library code throws these for anything a user can
// cause (bad files, bad options, failed I/O); the CLI and GUI catch them at their
// boundary and map them to one line and an exit code. Broken internal invariants
// are asserts, not exceptions.

#include <stdexcept>
#include <string>

namespace flue {

// Root of everything flue throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The input (a file, a flag, an option value) is wrong; the message names the
// place and what to change. CLI exit code 2.
class InputError : public Error {
 public:
  using Error::Error;
};

// Reading or writing failed for reasons outside the input's content (permissions,
// disk full, a device gone). CLI exit code 1.
class IoError : public Error {
 public:
  using Error::Error;
};

// The user asked to stop (a progress callback returned false).
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

}  // namespace flue
