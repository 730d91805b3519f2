#include "io/problem.h"

#include <algorithm>
#include <filesystem>

#include "io/error.h"

namespace flue::io {

std::size_t Problems::CountErrors() const {
  return static_cast<std::size_t>(std::count_if(items_.begin(), items_.end(), [](const Problem& p) {
    return p.severity == Severity::kError;
  }));
}

void Problems::ThrowIfErrors(const std::string& what, std::size_t max_listed) const {
  const std::size_t errors = CountErrors();
  if (errors == 0) return;
  std::string message = what + ": " + std::to_string(errors) + " error(s)";
  std::size_t listed = 0;
  for (const Problem& p : items_) {
    if (p.severity != Severity::kError) continue;
    if (listed++ == max_listed) {
      message += "\n  ... and " + std::to_string(errors - max_listed) + " more";
      break;
    }
    message += "\n  " + p.ToString();
  }
  throw InputError(message);
}

std::string RelativePlace(const std::string& root, const std::string& path) {
  namespace fs = std::filesystem;
  if (root.empty()) return path;
  const fs::path rel = fs::path(path).lexically_relative(root);
  if (rel.empty() || *rel.begin() == "..") return path;
  return rel.generic_string();
}

}  // namespace flue::io
