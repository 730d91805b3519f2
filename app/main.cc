// flue: the ground-station command line. `flue --help` lists the commands.

#include <cstdio>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "app/commands.h"
#include "app/version.h"
#include "io/error.h"

namespace {

int Run(int argc, char** argv) {
  namespace app = flue::app;
  CLI::App cli{
      "flue: chimney inspection ground station (ingest, reconstruction, unwrapping, "
      "missions)",
      "flue"};
  cli.set_version_flag("--version", std::string("flue ") + flue::kVersion);
  int verbosity = 0;
  bool quiet = false;
  cli.add_flag("-v,--verbose", verbosity, "More log output (-v info, -vv debug)");
  cli.add_flag("-q,--quiet", quiet, "No progress output");
  cli.require_subcommand(1);

  app::CommandContext context;
  app::AddCheckCommand(cli, context);
  app::AddFastCommand(cli, context);
  app::AddDevignetteCommand(cli, context);
  app::AddSimulateCommand(cli, context);
  app::AddPlanCommand(cli, context);
  app::AddMissionCommand(cli, context);
  app::AddUnwrapCommand(cli, context);
  app::AddDenseCommand(cli, context);
  app::AddJobsCommand(cli, context);
  app::AddProjectCommand(cli, context);
  app::AddDefectsCommand(cli, context);
  app::AddImportCommand(cli, context);
  app::AddFuseCommand(cli, context);
  app::AddTagsCommand(cli, context);
  app::AddElevationCommand(cli, context);

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? app::kExitOk : app::kExitBadInput;
  }

  auto logger = spdlog::stderr_color_mt("flue");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%^%l%$: %v");
  spdlog::set_level(verbosity >= 2   ? spdlog::level::debug
                    : verbosity == 1 ? spdlog::level::info
                                     : spdlog::level::warn);

  app::ConsoleProgress progress(quiet);
  context.progress = &progress;
  try {
    const int code = context.run();
    progress.Finish();
    return code;
  } catch (const flue::Cancelled&) {
    progress.Finish();
    std::fprintf(stderr, "flue: cancelled\n");
    return 130;
  } catch (const flue::InputError& e) {
    progress.Finish();
    std::fprintf(stderr, "flue: %s\n", e.what());
    return app::kExitBadInput;
  } catch (const flue::Error& e) {
    progress.Finish();
    std::fprintf(stderr, "flue: %s\n", e.what());
    return app::kExitFailure;
  } catch (const std::exception& e) {
    progress.Finish();
    std::fprintf(stderr, "flue: internal error: %s\n", e.what());
    return app::kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (...) {
    std::fprintf(stderr, "flue: internal error\n");
    return flue::app::kExitFailure;
  }
}
