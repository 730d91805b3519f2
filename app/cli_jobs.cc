// flue jobs: what a project database records (jobs, their stages and logs).

#include <ctime>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "io/error.h"
#include "io/project_db.h"

namespace flue::app {
namespace {

std::string LocalTime(double unix_s) {
  if (unix_s <= 0) return "-";
  const std::time_t t = static_cast<std::time_t>(unix_s);
  std::tm tm{};
  localtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &tm);
  return text;
}

}  // namespace

void AddJobsCommand(CLI::App& app, CommandContext& context) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "jobs",
      "List the jobs a project database records (`flue dense --project`), newest first, "
      "with their stages, times and log files.");
  cmd->add_option("PROJECT", *path, "Project database (SQLite)")->required();
  cmd->callback([=, &context] {
    context.run = [=] {
      if (!std::filesystem::exists(*path)) throw InputError(*path + ": no such project database");
      const io::ProjectDatabase db(*path, io::ProjectAccess::kReadOnly);
      for (const io::JobRecord& j : db.Jobs()) {
        std::cout << "job " << j.id << ": " << j.kind << " " << j.status << ", started "
                  << LocalTime(j.started_unix_s) << ", " << j.input << " -> " << j.workspace
                  << "\n";
        if (!j.message.empty()) std::cout << "  " << j.message << "\n";
        for (const io::StageRecord& s : db.Stages(j.id)) {
          std::cout << "  " << std::left << std::setw(20) << s.name << std::setw(12) << s.status
                    << std::right << std::fixed << std::setprecision(1) << std::setw(8) << s.seconds
                    << " s";
          if (!s.log.empty() && std::filesystem::exists(s.log)) std::cout << "  " << s.log;
          std::cout << "\n";
        }
      }
      return kExitOk;
    };
  });
}

}  // namespace flue::app
