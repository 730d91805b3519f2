#pragma once

// A problem found in a recording: where it is and what is wrong. Readers collect
// these instead of stopping at the first one, so `flue check` can report every
// fault of a flight in one pass.

#include <cstddef>
#include <string>
#include <vector>

namespace flue::io {

enum class Severity { kWarning, kError };

struct Problem {
  Severity severity = Severity::kError;
  // "mav0/cam1/data.csv:57" or "camchain.yaml:12" or "mav0/cam0/data/123.png";
  // relative to the flight folder where possible.
  std::string place;
  std::string message;

  // "place: message", the form every tool prints.
  std::string ToString() const { return place.empty() ? message : place + ": " + message; }
};

// Collects problems; a thin vector with helpers so readers stay short.
class Problems {
 public:
  void Error(std::string place, std::string message) {
    items_.push_back({Severity::kError, std::move(place), std::move(message)});
  }
  void Warning(std::string place, std::string message) {
    items_.push_back({Severity::kWarning, std::move(place), std::move(message)});
  }
  void Append(const Problems& other) {
    items_.insert(items_.end(), other.items_.begin(), other.items_.end());
  }
  const std::vector<Problem>& items() const { return items_; }
  std::size_t CountErrors() const;
  std::size_t CountWarnings() const { return items_.size() - CountErrors(); }
  bool HasErrors() const { return CountErrors() > 0; }

  // Throws flue::InputError listing the first `max_listed` errors, if any.
  void ThrowIfErrors(const std::string& what, std::size_t max_listed = 10) const;

 private:
  std::vector<Problem> items_;
};

// Path of `path` relative to `root` when it lies below it, else `path` itself;
// used to name places the way a user sees them in the flight folder.
std::string RelativePlace(const std::string& root, const std::string& path);

}  // namespace flue::io
