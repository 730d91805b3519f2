// flue project PROJECT [--wall DIR] [--flight DIR] [--poses FILE] [--mesh FILE]:
// what a review project works on. flue defects add|list|set|rm|restore|export:
// the defects the operator marks, the same rows flue-review writes.

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "io/defects_file.h"
#include "io/error.h"
#include "io/json_file.h"
#include "io/project_db.h"
#include "pipeline/project.h"

namespace flue::app {
namespace fs = std::filesystem;
namespace {

struct ProjectArgs {
  std::string path, wall, flight, poses, mesh;
};

void RequireExisting(const std::string& path, const std::string& what) {
  if (!fs::exists(path)) throw InputError(path + ": no such " + what);
}

int RunProject(const ProjectArgs& a) {
  if (!a.wall.empty()) io::ReadWallFile(a.wall);  // names what is wrong with it
  if (!a.flight.empty() && !fs::is_directory(a.flight))
    throw InputError(a.flight + ": no such flight folder");
  if (!a.poses.empty()) RequireExisting(a.poses, "pose file");
  if (!a.mesh.empty()) RequireExisting(a.mesh, "mesh");
  io::ProjectDatabase db(a.path);
  if (!a.wall.empty()) db.SetInput("wall", a.wall);
  if (!a.flight.empty()) db.SetInput("flight", a.flight);
  if (!a.poses.empty()) db.SetInput("poses", a.poses);
  if (!a.mesh.empty()) db.SetInput("mesh", a.mesh);
  std::cout << a.path << ": " << db.Defects().size() << " defect(s), " << db.Jobs().size()
            << " job(s)\n";
  for (const auto& [name, path] : db.Inputs())
    std::cout << "  " << std::left << std::setw(7) << name << path
              << (fs::exists(path) ? "" : "  (missing)") << "\n";
  return kExitOk;
}

// "0.25x0.12" in metres.
void ParseBox(const std::string& text, io::DefectRecord& d) {
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%lf%c%lf%c", &d.width_m, &x, &d.height_m, &extra) != 3 ||
      (x != 'x' && x != 'X') || !(d.width_m > 0) || !(d.height_m > 0))
    throw InputError("--box '" + text + "': expected WIDTHxHEIGHT in metres, e.g. 0.25x0.12");
}

struct DefectArgs {
  std::string project;
  io::DefectRecord defect;
  std::string box;
  std::vector<std::int64_t> ids;
  io::DefectFilter filter;
  bool removed = false, json = false;
  std::string out;
  // set: which fields were given
  CLI::Option *category = nullptr, *severity = nullptr, *note = nullptr, *image = nullptr;
};

nlohmann::json DefectJson(const io::DefectRecord& d) {
  nlohmann::json j = {{"id", d.id},
                      {"u_m", d.u_m},
                      {"v_m", d.v_m},
                      {"category", d.category},
                      {"severity", d.severity},
                      {"note", d.note},
                      {"created_unix_s", d.created_unix_s}};
  if (d.IsBox()) j["box_m"] = {d.width_m, d.height_m};
  if (!d.image.empty()) j["image"] = d.image;
  if (d.view_pose) j["view_pose"] = *d.view_pose;
  if (d.removed) j["removed"] = true;
  return j;
}

int RunDefectsList(const DefectArgs& a) {
  const std::unique_ptr<io::ProjectDatabase> db =
      pipeline::OpenProject(a.project, io::ProjectAccess::kReadOnly);
  std::vector<io::DefectRecord> shown;
  for (const io::DefectRecord& d : db->Defects(a.removed))
    if (a.filter.Matches(d)) shown.push_back(d);
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const io::DefectRecord& d : shown) j.push_back(DefectJson(d));
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << std::left << std::setw(5) << "id" << std::setw(15) << "category" << std::setw(4)
            << "sev" << std::right << std::setw(9) << "u m" << std::setw(9) << "v m"
            << std::setw(13) << "box m"
            << "  note\n";
  for (const io::DefectRecord& d : shown) {
    std::ostringstream box;
    if (d.IsBox()) box << std::fixed << std::setprecision(2) << d.width_m << "x" << d.height_m;
    std::cout << std::left << std::setw(5) << d.id << std::setw(15) << d.category << std::setw(4)
              << d.severity << std::right << std::fixed << std::setprecision(3) << std::setw(9)
              << d.u_m << std::setw(9) << d.v_m << std::setw(13)
              << (box.str().empty() ? "-" : box.str()) << "  " << d.note
              << (d.removed ? " (removed)" : "") << "\n";
  }
  std::cout << shown.size() << " defect(s)\n";
  return kExitOk;
}

// defects.json in the chimney frame, as `flue plan reinspect` reads it.
int RunDefectsExport(const DefectArgs& a) {
  const std::unique_ptr<io::ProjectDatabase> db =
      pipeline::OpenProject(a.project, io::ProjectAccess::kReadOnly);
  const io::WallImageGrid wall = pipeline::ProjectWall(*db, a.project);
  io::DefectsFile out;
  out.frame =
      "chimney: the wall's fitted axis is z, from its lowest point; theta from +x (wall.json)";
  for (const io::DefectRecord& d : db->Defects()) {
    io::DefectEntry& e = out.defects.emplace_back();
    e.id = d.id;
    e.position_m = wall.ChimneyPoint({d.u_m, d.v_m});
    e.fields = DefectJson(d);
    e.fields.erase("id");
    e.fields["theta_deg"] = wall.ThetaDeg({d.u_m, d.v_m});
    if (d.view_pose) {
      const auto& v = *d.view_pose;
      e.inspection_pose = io::InspectionPose{{v[0], v[1], v[2]}, v[3]};
    }
  }
  io::WriteDefectsFile(a.out, out);
  std::cout << "wrote " << out.defects.size() << " defect(s) to " << a.out << "\n";
  return kExitOk;
}

void AddDefectFields(CLI::App& cmd, DefectArgs& a) {
  std::string categories;
  for (const std::string& c : io::DefectCategories())
    categories += (categories.empty() ? "" : ", ") + c;
  a.category = cmd.add_option("--category", a.defect.category, "One of: " + categories)
                   ->capture_default_str();
  a.severity = cmd.add_option("--severity", a.defect.severity, "1 (note it) to 5 (act now)")
                   ->capture_default_str();
  a.note = cmd.add_option("--note", a.defect.note, "Free text");
  a.image = cmd.add_option("--image", a.defect.image,
                           "The source image that defines the inspection view");
}

}  // namespace

void AddProjectCommand(CLI::App& app, CommandContext& context) {
  auto a = std::make_shared<ProjectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "project",
      "Create a review project (SQLite) or set what it works on; prints its inputs. Paths are "
      "stored relative to the project's folder.");
  cmd->add_option("PROJECT", a->path, "Project database, created if missing")->required();
  cmd->add_option("--wall", a->wall, "A `flue unwrap` output folder (wall.json)");
  cmd->add_option("--flight", a->flight, "The flight (ASL/EuRoC folder) for its source images");
  cmd->add_option("--poses", a->poses,
                  "Poses of the flight in the mesh's frame (e.g. flue fast's trajectory.tum)");
  cmd->add_option("--mesh", a->mesh, "The mesh the wall was unwrapped from");
  cmd->callback([a, &context] { context.run = [a] { return RunProject(*a); }; });
}

void AddDefectsCommand(CLI::App& app, CommandContext& context) {
  CLI::App* defects = app.add_subcommand(
      "defects", "Mark, list and remove defects in a review project (what flue-review does)");
  defects->require_subcommand(1);

  auto add = std::make_shared<DefectArgs>();
  CLI::App* add_cmd = defects->add_subcommand("add", "Add a defect at (u, v) on the wall");
  add_cmd->add_option("PROJECT", add->project, "Project database")->required();
  add_cmd->add_option("--u", add->defect.u_m, "Arc length along the wall, m (wall.json)")
      ->required();
  add_cmd->add_option("--v", add->defect.v_m, "Height along the axis, m")->required();
  add_cmd->add_option("--box", add->box, "WIDTHxHEIGHT in metres (default: a point)");
  AddDefectFields(*add_cmd, *add);
  add_cmd->callback([add, &context] {
    context.run = [add] {
      if (!add->box.empty()) ParseBox(add->box, add->defect);
      const std::unique_ptr<io::ProjectDatabase> db = pipeline::OpenProject(add->project);
      const std::int64_t id = db->AddDefect(add->defect);
      std::cout << "defect " << id << " added\n";
      return kExitOk;
    };
  });

  auto list = std::make_shared<DefectArgs>();
  CLI::App* list_cmd = defects->add_subcommand("list", "List the defects, oldest first");
  list_cmd->add_option("PROJECT", list->project, "Project database")->required();
  list_cmd->add_option("--category", list->filter.category, "Only this category");
  list_cmd->add_option("--min-severity", list->filter.min_severity, "Only this severe or worse");
  list_cmd->add_flag("--removed", list->removed, "Include removed defects");
  list_cmd->add_flag("--json", list->json, "JSON instead of a table");
  list_cmd->callback([list, &context] { context.run = [list] { return RunDefectsList(*list); }; });

  auto set = std::make_shared<DefectArgs>();
  CLI::App* set_cmd = defects->add_subcommand("set", "Change a defect's fields");
  set_cmd->add_option("PROJECT", set->project, "Project database")->required();
  set_cmd->add_option("ID", set->ids, "Defect id")->required()->expected(1);
  AddDefectFields(*set_cmd, *set);
  set_cmd->callback([set, &context] {
    context.run = [set] {
      const std::unique_ptr<io::ProjectDatabase> db = pipeline::OpenProject(set->project);
      io::DefectRecord d = db->Defect(set->ids.at(0));
      if (set->category->count() > 0) d.category = set->defect.category;
      if (set->severity->count() > 0) d.severity = set->defect.severity;
      if (set->note->count() > 0) d.note = set->defect.note;
      if (set->image->count() > 0) d.image = set->defect.image;
      db->UpdateDefect(d);
      std::cout << "defect " << d.id << " updated\n";
      return kExitOk;
    };
  });

  for (const bool restore : {false, true}) {
    auto rm = std::make_shared<DefectArgs>();
    CLI::App* rm_cmd = defects->add_subcommand(
        restore ? "restore" : "rm",
        restore ? "Bring removed defects back" : "Remove defects (`restore` undoes it)");
    rm_cmd->add_option("PROJECT", rm->project, "Project database")->required();
    rm_cmd->add_option("IDS", rm->ids, "Defect ids")->required();
    rm_cmd->callback([rm, restore, &context] {
      context.run = [rm, restore] {
        const std::unique_ptr<io::ProjectDatabase> db = pipeline::OpenProject(rm->project);
        for (const std::int64_t id : rm->ids) {
          if (restore)
            db->RestoreDefect(id);
          else
            db->RemoveDefect(id);
          std::cout << "defect " << id << (restore ? " restored\n" : " removed\n");
        }
        return kExitOk;
      };
    });
  }

  auto exp = std::make_shared<DefectArgs>();
  CLI::App* exp_cmd = defects->add_subcommand(
      "export",
      "Write defects.json with positions in the chimney frame (for `flue plan reinspect`)");
  exp_cmd->add_option("PROJECT", exp->project, "Project database")->required();
  exp_cmd->add_option("--out", exp->out, "defects.json to write")->required();
  exp_cmd->callback([exp, &context] { context.run = [exp] { return RunDefectsExport(*exp); }; });
}

}  // namespace flue::app
