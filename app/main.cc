// flue: the ground-station command line. `flue --help` lists the commands.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "app/commands.h"
#include "app/version.h"
#include "io/allocator.h"
#include "io/error.h"

namespace {

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// The first word that is not a command where one is expected ("flue landng
// --help"): CLI11 would print the main help for it and exit 0, so a script
// could not tell a typo from success. Empty when every command word is known.
std::string UnknownCommand(const CLI::App& cli, int argc, char** argv) {
  const CLI::App* at = &cli;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") break;
    if (word.empty() || word[0] == '-') continue;  // flags: the command levels take no values
    const std::vector<const CLI::App*> commands =
        at->get_subcommands([](const CLI::App*) { return true; });
    if (commands.empty()) break;  // a leaf command: the rest are its arguments
    const CLI::App* next = nullptr;
    for (const CLI::App* c : commands)
      if (c->check_name(word)) next = c;
    if (next != nullptr) {
      at = next;
      continue;
    }
    const std::string where = at == &cli ? "flue" : "flue " + at->get_name();
    std::string nearest;
    std::size_t best = std::string::npos;
    for (const CLI::App* c : commands) {
      const std::size_t d = EditDistance(word, c->get_name());
      if (d < best) best = d, nearest = c->get_name();
    }
    std::string message = "unknown command '" + word + "'";
    if (best <= std::max<std::size_t>(2, word.size() / 3))
      message += " (did you mean '" + nearest + "'?)";
    return message + "; `" + where + " --help` lists the commands";
  }
  return {};
}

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
  app::AddReportCommand(cli, context);
  app::AddLandingCommand(cli, context);
  app::AddElevationCommand(cli, context);

  if (const std::string unknown = UnknownCommand(cli, argc, argv); !unknown.empty()) {
    std::fprintf(stderr, "flue: %s\n", unknown.c_str());
    return app::kExitBadInput;
  }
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
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that the system refuses (a symlink loop, a name
    // too long): bad input, named by the error itself.
    progress.Finish();
    std::fprintf(stderr, "flue: %s: %s\n", e.path1().c_str(), e.code().message().c_str());
    return app::kExitBadInput;
  } catch (const std::exception& e) {
    progress.Finish();
    std::fprintf(stderr, "flue: internal error: %s\n", e.what());
    return app::kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) {
  flue::KeepFreedMemoryForReuse();
  try {
    return Run(argc, argv);
  } catch (...) {
    std::fprintf(stderr, "flue: internal error\n");
    return flue::app::kExitFailure;
  }
}
