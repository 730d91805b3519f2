// flue plan ...: mission planning commands. So far: `flue plan tsp FILE.tsp`,
// the visiting-order solver on a TSPLIB problem (to check it against published
// optima).

#include <iostream>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "planning/tsp.h"
#include "planning/tsplib.h"

namespace flue::app {

namespace {

struct TspArgs {
  std::string file;
  std::string tour_out;
  bool json = false;
  plan::TspOptions options;
};

int RunTsp(TspArgs& args, CommandContext& context) {
  const plan::TsplibProblem problem = plan::ReadTsplib(args.file);
  args.options.progress = context.progress->Callback();
  const plan::TspSummary s = plan::SolveTsp(problem.distances, args.options);
  context.progress->Finish();
  if (!args.tour_out.empty()) plan::WriteTsplibTour(args.tour_out, problem.name, s.tour, s.cost);
  std::vector<int> one_based;
  for (const int node : s.tour) one_based.push_back(node + 1);
  if (args.json) {
    std::cout << nlohmann::json{{"name", problem.name}, {"nodes", s.tour.size()},
                                {"length", s.cost},     {"optimal", s.optimal},
                                {"method", s.method},   {"seconds", s.seconds},
                                {"tour", one_based}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << problem.name << ": " << s.tour.size() << " nodes, tour length " << s.cost
              << (s.optimal ? " (optimal, " : " (heuristic, ") << s.method << ", " << s.seconds
              << " s)\n";
  }
  return kExitOk;
}

}  // namespace

void AddPlanCommand(CLI::App& app, CommandContext& context) {
  CLI::App* plan_cmd = app.add_subcommand("plan", "Plan missions (visiting order so far)");
  plan_cmd->require_subcommand(1);
  auto args = std::make_shared<TspArgs>();
  CLI::App* tsp = plan_cmd->add_subcommand(
      "tsp",
      "Solve a TSPLIB problem (EUC_2D, CEIL_2D, GEO, EXPLICIT): exact (Held-Karp) up to "
      "--exact-max nodes, iterated 2-opt/Or-opt local search beyond");
  tsp->add_option("FILE", args->file, "TSPLIB .tsp file")->required()->check(CLI::ExistingFile);
  tsp->add_option("--tour", args->tour_out, "Write the tour as a TSPLIB .tour file");
  tsp->add_option("--exact-max", args->options.exact_max_nodes, "Largest problem solved exactly")
      ->capture_default_str()
      ->check(CLI::Range(1, 20));
  tsp->add_option("--restarts", args->options.restarts, "Heuristic restarts")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  tsp->add_option("--seed", args->options.seed, "Random seed")->capture_default_str();
  tsp->add_flag("--json", args->json, "Print the result as JSON");
  tsp->callback(
      [args, &context] { context.run = [args, &context] { return RunTsp(*args, context); }; });
}

}  // namespace flue::app
