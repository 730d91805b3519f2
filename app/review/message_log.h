#pragma once

// What flue-review tells the operator: the last few messages for the window's
// Messages panel, each also a "flue-review: ..." line on stderr, which is what
// scripts and the tests read. Shared by the app and its panels, so that a
// failed action anywhere ends as one line instead of ending the session.

#include <cstddef>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace flue::review {

class MessageLog {
 public:
  static constexpr std::size_t kKept = 8;

  void Add(const std::string& text) {
    recent_.push_back(text);
    if (recent_.size() > kKept) recent_.erase(recent_.begin());
    std::cerr << "flue-review: " << text << "\n";
  }
  const std::vector<std::string>& recent() const { return recent_; }

  // Runs `f` (a GUI action), adding what it throws instead of ending the
  // session.
  template <typename F>
  void Guarded(F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      Add(e.what());
    }
  }

 private:
  std::vector<std::string> recent_;
};

}  // namespace flue::review
