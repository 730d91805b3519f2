#pragma once

// Each subcommand registers itself on the CLI11 app and leaves the work to run
// after parsing in `run`; main maps exceptions to exit codes (STYLE.md rule 2).

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "app/console_progress.h"

namespace flue::app {

struct CommandContext {
  std::function<int()> run;  // set by the chosen subcommand
  ConsoleProgress* progress = nullptr;
};

// Exit codes shared by all commands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // internal failure, or warnings under --strict
inline constexpr int kExitBadInput = 2;

// "960x600" -> width, height; flue::InputError naming `option` otherwise.
void ParseSize(const std::string& option, const std::string& text, int& width, int& height);

void AddCheckCommand(CLI::App& app, CommandContext& context);
void AddFastCommand(CLI::App& app, CommandContext& context);
void AddDevignetteCommand(CLI::App& app, CommandContext& context);
void AddSimulateCommand(CLI::App& app, CommandContext& context);
void AddPlanCommand(CLI::App& app, CommandContext& context);
void AddMissionCommand(CLI::App& app, CommandContext& context);
void AddUnwrapCommand(CLI::App& app, CommandContext& context);
void AddDenseCommand(CLI::App& app, CommandContext& context);
void AddJobsCommand(CLI::App& app, CommandContext& context);
void AddProjectCommand(CLI::App& app, CommandContext& context);
void AddDefectsCommand(CLI::App& app, CommandContext& context);
// `flue defects suggest` (cli_suggest.cc), under `defects`.
void AddDefectsSuggestCommand(CLI::App& defects, CommandContext& context);
void AddImportCommand(CLI::App& app, CommandContext& context);
void AddFuseCommand(CLI::App& app, CommandContext& context);
void AddTagsCommand(CLI::App& app, CommandContext& context);
void AddReportCommand(CLI::App& app, CommandContext& context);
void AddLandingCommand(CLI::App& app, CommandContext& context);
void AddElevationCommand(CLI::App& app, CommandContext& context);

}  // namespace flue::app
