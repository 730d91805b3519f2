// `flue defects suggest`: defect candidates on the project's wall, and their
// review from scripts (--accept, --reject); flue-review shows the same table.

#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "io/error.h"
#include "pipeline/project.h"
#include "pipeline/suggest_job.h"

namespace flue::app {
namespace {

struct SuggestArgs {
  std::string project, wall;
  std::vector<std::int64_t> accept, reject;
  int severity = 0;  // 0: each suggestion's guess
  bool list = false, json = false;
  pipeline::SuggestOptions options;
};

void PrintSuggestions(const io::ProjectDatabase& db, bool json) {
  const std::vector<io::SuggestionRecord> all = db.Suggestions();
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const io::SuggestionRecord& r : all) {
      nlohmann::json shape = nlohmann::json::array();
      for (const auto& p : r.shape_uv) shape.push_back({p[0], p[1]});
      out.push_back({{"id", r.id},
                     {"category", r.category},
                     {"status", r.status},
                     {"score", r.score},
                     {"depth_mm", r.depth_mm},
                     {"sigmas", r.sigmas},
                     {"area_m2", r.area_m2},
                     {"length_m", r.length_m},
                     {"box_uv_m", {r.u_min_m, r.v_min_m, r.u_max_m, r.v_max_m}},
                     {r.polyline ? "polyline_uv_m" : "polygon_uv_m", shape},
                     {"defect", r.defect_id}});
    }
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::printf("%5s  %-13s %-8s %7s %9s %7s  %s\n", "id", "category", "status", "score", "depth_mm",
              "sigmas", "u, v (m)");
  for (const io::SuggestionRecord& r : all)
    std::printf("%5lld  %-13s %-8s %7.1f %+9.1f %7.1f  %.2f-%.2f, %.2f-%.2f%s\n",
                static_cast<long long>(r.id), r.category.c_str(), r.status.c_str(), r.score,
                r.depth_mm, r.sigmas, r.u_min_m, r.u_max_m, r.v_min_m, r.v_max_m,
                r.defect_id > 0 ? (" -> defect " + std::to_string(r.defect_id)).c_str() : "");
}

int RunSuggest(SuggestArgs& a, CommandContext& context) {
  const std::unique_ptr<io::ProjectDatabase> db = pipeline::OpenProject(a.project);
  if (!a.accept.empty() || !a.reject.empty() || a.list) {
    for (const std::int64_t id : a.accept)
      std::cout << "suggestion " << id << " accepted as defect "
                << db->AcceptSuggestion(id, a.severity) << "\n";
    for (const std::int64_t id : a.reject) {
      db->RejectSuggestion(id);
      std::cout << "suggestion " << id << " rejected\n";
    }
    if (a.list) PrintSuggestions(*db, a.json);
    return kExitOk;
  }
  const std::string wall = a.wall.empty() ? pipeline::ProjectWall(*db, a.project).folder : a.wall;
  a.options.progress = context.progress->Callback();
  const pipeline::SuggestIntoProjectSummary s =
      pipeline::SuggestIntoProject(db.get(), wall, a.options);
  context.progress->Finish();
  const double area_m2 =
      s.scan.width_px * s.scan.height_px * 1e-6 * s.scan.mm_per_px * s.scan.mm_per_px;
  std::printf(
      "%s: %d x %d px (%.1f m^2) in %zu blocks, %.1f s; %zu suggestions stored, %zu left out "
      "(accepted, rejected or marked before), %zu earlier open ones replaced; masked: %.2f m^2 "
      "of installations (ladders, pipes), %.2f m^2 of openings\n",
      wall.c_str(), s.scan.width_px, s.scan.height_px, area_m2, s.scan.blocks, s.scan.seconds,
      s.stored, s.skipped_known, s.replaced,
      s.scan.masked_installation_px * 1e-6 * s.scan.mm_per_px * s.scan.mm_per_px,
      s.scan.masked_opening_px * 1e-6 * s.scan.mm_per_px * s.scan.mm_per_px);
  if (a.json) PrintSuggestions(*db, true);
  return kExitOk;
}

}  // namespace

void AddDefectsSuggestCommand(CLI::App& defects, CommandContext& context) {
  auto a = std::make_shared<SuggestArgs>();
  CLI::App* cmd = defects.add_subcommand(
      "suggest",
      "Find defect candidates on the project's wall (the deviation layer of `flue unwrap`): "
      "recesses and protrusions (missing bricks, spalling) and cracks, with the masonry's joints, "
      "ladders and openings left out. They are stored as suggestions, apart from the defects, to "
      "accept or reject here or in flue-review; a rejected one is not proposed again.");
  cmd->add_option("PROJECT", a->project, "Project database (flue project)")->required();
  cmd->add_option("--wall", a->wall, "A `flue unwrap` folder instead of the project's wall");
  cmd->add_option("--accept", a->accept, "Accept suggestions by id: each becomes a defect");
  cmd->add_option("--reject", a->reject, "Reject suggestions by id (kept, not proposed again)");
  cmd->add_option("--severity", a->severity,
                  "Severity of accepted defects (1-5); default: guessed from each suggestion "
                  "(a crack by length and depth, a missing brick 4, spalling by depth and area)")
      ->check(CLI::Range(1, io::kMaxSeverity));
  cmd->add_flag("--list", a->list, "List the suggestions (with --accept/--reject: after them)");
  cmd->add_flag("--json", a->json, "List as JSON");
  recon::DefectSuggestOptions& d = a->options.detect;
  cmd->add_option("--min-depth", d.min_depth_mm, "Recesses and protrusions at least this deep, mm")
      ->capture_default_str();
  cmd->add_option("--min-sigmas", d.min_sigmas,
                  "... and this many robust sigmas of the wall around them")
      ->capture_default_str();
  cmd->add_option("--min-area", d.min_area_m2, "Smallest region proposed, m^2")
      ->capture_default_str();
  cmd->add_option("--max-area", d.max_area_m2,
                  "Recesses larger than this are openings (doors, inlets), not proposed, m^2")
      ->capture_default_str();
  cmd->add_option("--max-protrusion", d.max_protrusion_mm,
                  "What stands out further is an installation (ladder, pipe), mm")
      ->capture_default_str();
  cmd->add_option("--crack-min-length", d.crack_min_length_m, "Shortest crack proposed, m")
      ->capture_default_str();
  cmd->add_option("--threads", a->options.threads, "Worker threads (0: all cores)")
      ->capture_default_str();
  cmd->callback([a, &context] { context.run = [a, &context] { return RunSuggest(*a, context); }; });
}

}  // namespace flue::app
