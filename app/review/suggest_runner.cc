#include "app/review/suggest_runner.h"

#include <cstdio>

#include "io/error.h"
#include "pipeline/project.h"

namespace flue::review {

SuggestRunner::~SuggestRunner() {
  cancel_ = true;
  if (thread_.joinable()) thread_.join();
}

bool SuggestRunner::Start(const std::string& project_path, pipeline::SuggestOptions options) {
  if (running_) return false;
  if (thread_.joinable()) thread_.join();
  running_ = true;
  cancel_ = false;
  done_ = total_ = 0;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    outcome_.reset();
  }
  options.progress = [this](const Progress& p) {
    done_ = p.done;
    total_ = p.total;
    return !cancel_;
  };
  thread_ = std::thread([this, project_path, options] {
    Outcome out;
    try {
      const std::unique_ptr<io::ProjectDatabase> db = pipeline::OpenProject(project_path);
      const std::string wall = pipeline::ProjectWall(*db, project_path).folder;
      const pipeline::SuggestIntoProjectSummary s =
          pipeline::SuggestIntoProject(db.get(), wall, options);
      char text[300];
      std::snprintf(text, sizeof text,
                    "suggestions: %zu stored in %.1f s (%zu blocks), %zu left out (decided or "
                    "marked before), %zu earlier open ones replaced",
                    s.stored, s.scan.seconds, s.scan.blocks, s.skipped_known, s.replaced);
      out = {true, text};
    } catch (const Cancelled&) {
      out = {false, "suggestions: cancelled; the project's suggestions are as they were"};
    } catch (const std::exception& e) {
      out = {false, std::string("suggestions: ") + e.what()};
    }
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      outcome_ = std::move(out);
    }
    running_ = false;
  });
  return true;
}

std::optional<SuggestRunner::Outcome> SuggestRunner::Take() {
  if (running_) return std::nullopt;
  const std::lock_guard<std::mutex> lock(mutex_);
  std::optional<Outcome> out = std::move(outcome_);
  outcome_.reset();
  return out;
}

}  // namespace flue::review
