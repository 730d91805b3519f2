// flue plan ...: mission planning commands: `flue plan coverage` (the coverage
// spiral as QGroundControl plans) and `flue plan tsp FILE.tsp` (the visiting-order
// solver on a TSPLIB problem, to check it against published optima).

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "io/defects_file.h"
#include "io/error.h"
#include "io/json_file.h"
#include "io/kalibr.h"
#include "io/text_lines.h"
#include "pipeline/mission_files.h"
#include "pipeline/project.h"
#include "planning/coverage.h"
#include "planning/mission_builder.h"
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
    std::cout << nlohmann::json{{"name", problem.name},
                                {"nodes", s.tour.size()},
                                {"length", s.cost},
                                {"optimal", s.optimal},
                                {"method", s.method},
                                {"seconds", s.seconds},
                                {"time_limit_reached", s.time_limit_reached},
                                {"tour", one_based}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << problem.name << ": " << s.tour.size() << " nodes, tour length " << s.cost
              << (s.optimal ? " (optimal, " : " (heuristic, ") << s.method << ", " << s.seconds
              << " s" << (s.time_limit_reached ? ", stopped at the time limit" : "") << ")\n";
  }
  return kExitOk;
}

struct CoverageArgs {
  plan::CoverageOptions options;
  plan::MissionFrame frame;
  std::string out_dir;
  std::string calib;
  plan::MissionFrameText place;
  bool octagonal = false;
  double fov_along_deg = 0, fov_across_deg = 0;
};

// "A,B,C" -> three numbers; `flag` and `expected` name them in the error.
Eigen::Vector3d ParseTriple(const std::string& text, const std::string& flag,
                            const std::string& expected) {
  Eigen::Vector3d p;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &p.x(), &p.y(), &p.z(), &extra) != 3) {
    throw InputError(flag + " '" + text + "': expected " + expected);
  }
  return p;
}

int RunCoverage(CoverageArgs& args) {
  auto& o = args.options;
  o.chimney.section = args.octagonal ? io::ChimneySection::kOctagonal : io::ChimneySection::kRound;
  if (!args.calib.empty()) {
    // cam0 of the rig; the long image side runs along the chimney axis.
    const io::Camera& cam = io::ReadCamchain(args.calib).at(0).camera;
    o.fov_along_axis_rad =
        2 * std::atan(std::max(cam.width(), cam.height()) / 2.0 / cam.intrinsics().fx);
    o.fov_across_rad =
        2 * std::atan(std::min(cam.width(), cam.height()) / 2.0 / cam.intrinsics().fy);
  }
  if (args.fov_along_deg > 0) o.fov_along_axis_rad = args.fov_along_deg * M_PI / 180;
  if (args.fov_across_deg > 0) o.fov_across_rad = args.fov_across_deg * M_PI / 180;
  args.place.ApplyTo(args.frame);
  const plan::CoveragePlan plan = plan::PlanCoverage(o);
  pipeline::WriteCoverage(args.out_dir, plan, args.frame);
  std::printf(
      "coverage: %zu flight(s), %.0f m2 of wall (%.0f m2 per flight), %.0f s of flight, pitch %.2f "
      "m, "
      "%.2f m/s; wrote %s/flight_NN.plan and coverage.json\n",
      plan.flights.size(), plan.total_area_m2, plan.total_area_m2 / plan.flights.size(),
      plan.total_time_s, plan.pitch_m, plan.speed_mps, args.out_dir.c_str());
  return kExitOk;
}

struct ReinspectArgs {
  std::string defects_file;
  std::string out_dir;
  plan::ReinspectionOptions options;
  plan::MissionFrame frame;
  plan::MissionFrameText place;
  std::string start = "0,0,1";
  std::string land;
  bool octagonal = false;
  bool chimney_given = false;  // --inradius-bottom, --inradius-top or --height
  io::DefectFilter filter;     // of a project's defects
};

Eigen::Vector3d ParsePoint(const std::string& text, const std::string& flag) {
  return ParseTriple(text, flag, "X,Y,Z in metres (chimney frame)");
}

// defects.json (io/defects_file.h) as planning targets.
std::vector<plan::DefectTarget> ReadDefects(const std::string& path) {
  std::vector<plan::DefectTarget> defects;
  for (const io::DefectEntry& e : io::ReadDefectsFile(path).defects) {
    plan::DefectTarget t(static_cast<int>(e.id), e.position_m);
    if (e.inspection_pose) {  // the view flue-review's operator chose
      t.view_position_m = e.inspection_pose->position_m;
      t.view_yaw_rad = e.inspection_pose->yaw_rad;
    }
    defects.push_back(t);
  }
  return defects;
}

int RunReinspect(ReinspectArgs& args) {
  auto& o = args.options;
  o.chimney.section = args.octagonal ? io::ChimneySection::kOctagonal : io::ChimneySection::kRound;
  o.start_m = ParsePoint(args.start, "--start");
  if (!args.land.empty()) o.landing_m = ParsePoint(args.land, "--land");
  args.place.ApplyTo(args.frame);
  std::vector<plan::DefectTarget> defects;
  if (pipeline::IsProjectDatabase(args.defects_file)) {
    // The project's own chimney, as flue-review plans it, unless one is given.
    if (!args.chimney_given) {
      const auto db = pipeline::OpenProject(args.defects_file, io::ProjectAccess::kReadOnly);
      o.chimney = pipeline::ChimneyFromWall(pipeline::ProjectWall(*db, args.defects_file),
                                            o.chimney.section);
    }
    defects = pipeline::DefectTargets(args.defects_file, args.filter);
  } else {
    defects = ReadDefects(args.defects_file);
  }
  const plan::ReinspectionPlan plan = [&] {
    try {
      return plan::PlanReinspection(defects, o);
    } catch (const InputError& e) {
      throw InputError(args.defects_file + ": " + e.what());  // the planner knows no file
    }
  }();
  pipeline::WriteReinspection(args.out_dir, plan, o, args.frame);
  std::printf("reinspection: %zu defects, order", plan.poses.size());
  for (const plan::InspectionPose& p : plan.poses) std::printf(" %d", p.defect_id);
  std::printf(", %.1f s of flight (%s%s); wrote %s/reinspect.plan and reinspection.json\n",
              plan.flight_time_s, plan.method.c_str(), plan.optimal ? ", optimal" : "",
              args.out_dir.c_str());
  return kExitOk;
}

// Options every planning command shares: the chimney, and where it stands.
void AddChimneyOptions(CLI::App& cmd, io::ChimneyGeometry& chimney, bool& octagonal) {
  cmd.add_option("--inradius-bottom", chimney.inradius_bottom_m, "Inradius at the floor, m")
      ->capture_default_str();
  cmd.add_option("--inradius-top", chimney.inradius_top_m, "Inradius at the top, m")
      ->capture_default_str();
  cmd.add_option("--height", chimney.height_m, "Height, m")->capture_default_str();
  cmd.add_flag("--octagonal", octagonal, "Octagonal section (inradius to the panels)");
}

void AddMissionFrameOptions(CLI::App& cmd, plan::MissionFrameText& place,
                            plan::MissionFrame& frame) {
  cmd.add_option("--origin", place.origin, "LAT,LON,ALT of the floor centre (the mission's home)")
      ->capture_default_str();
  cmd.add_option("--heading", frame.x_axis_heading_deg,
                 "Compass heading of the chimney frame's +x, deg")
      ->capture_default_str();
  cmd.add_option("--autopilot", place.autopilot, "px4 or ardupilot")->capture_default_str();
}

void AddReinspectCommand(CLI::App& plan_cmd, CommandContext& context) {
  auto args = std::make_shared<ReinspectArgs>();
  auto& o = args->options;
  CLI::App* cmd = plan_cmd.add_subcommand("reinspect",
                                          "Plan the reinspection flight: a pose per defect, the "
                                          "fastest visiting order, a QGroundControl "
                                          "plan and reinspection.json");
  cmd->add_option(
         "DEFECTS", args->defects_file,
         "defects.json (chimney frame), or a review project (its wall's frame; the chimney is then "
         "the wall's fitted one unless --inradius-bottom, --inradius-top or --height is given); "
         "at most " +
             std::to_string(plan::kMaxReinspectionDefects) + " defects, ids unique integers 0.." +
             std::to_string(io::kMaxDefectId))
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out_dir, "Output folder")->required();
  AddChimneyOptions(*cmd, o.chimney, args->octagonal);
  cmd->add_option("--standoff", o.standoff_m, "Camera to defect, m")->capture_default_str();
  cmd->add_option("--margin", o.safety_margin_m, "Least distance of a pose to the wall, m")
      ->capture_default_str();
  cmd->add_option("--hover", o.hover_s, "Hover at each pose, s")->capture_default_str();
  cmd->add_option("--speed", o.speed_mps, "Flight speed, m/s")->capture_default_str();
  cmd->add_option("--yaw-rate", o.yaw_rate_deg_s, "Yaw rate, deg/s")->capture_default_str();
  cmd->add_option("--start", args->start, "Start X,Y,Z in the chimney frame, m")
      ->capture_default_str();
  cmd->add_option("--land", args->land, "Landing spot X,Y,Z (default: below the start)");
  cmd->add_option("--min-severity", args->filter.min_severity,
                  "From a project: only defects this severe or worse");
  AddMissionFrameOptions(*cmd, args->place, args->frame);
  cmd->callback([args, cmd, &context] {
    args->chimney_given =
        cmd->count("--inradius-bottom") + cmd->count("--inradius-top") + cmd->count("--height") > 0;
    context.run = [args] { return RunReinspect(*args); };
  });
}

void AddCoverageCommand(CLI::App& plan_cmd, CommandContext& context) {
  auto args = std::make_shared<CoverageArgs>();
  auto& o = args->options;
  CLI::App* cmd = plan_cmd.add_subcommand(
      "coverage",
      "Plan the coverage spiral from chimney parameters and the camera; write QGroundControl .plan "
      "files, one per battery, and coverage.json");
  cmd->add_option("--out", args->out_dir, "Output folder")->required();
  AddChimneyOptions(*cmd, o.chimney, args->octagonal);
  cmd->add_option("--calib", args->calib,
                  "Kalibr camchain.yaml: the camera's field of view from cam0");
  cmd->add_option("--fov-along", args->fov_along_deg,
                  "Field of view along the axis, deg (overrides --calib)");
  cmd->add_option("--fov-across", args->fov_across_deg, "Field of view across the axis, deg");
  cmd->add_option("--standoff", o.standoff_m, "Distance to the wall, m")->capture_default_str();
  cmd->add_option("--overlap", o.overlap, "Image overlap, both ways")->capture_default_str();
  cmd->add_option("--speed", o.speed_mps, "Flight speed, m/s")->capture_default_str();
  cmd->add_option("--frame-rate", o.frame_rate_hz, "Camera frame rate, Hz")->capture_default_str();
  cmd->add_option("--start-height", o.start_height_m, "Height of the first turn, m")
      ->capture_default_str();
  cmd->add_option("--flight-time", o.flight_time_s, "Autonomous flight per battery, s")
      ->capture_default_str();
  AddMissionFrameOptions(*cmd, args->place, args->frame);
  cmd->callback([args, &context] { context.run = [args] { return RunCoverage(*args); }; });
}

}  // namespace

void AddPlanCommand(CLI::App& app, CommandContext& context) {
  CLI::App* plan_cmd =
      app.add_subcommand("plan", "Plan missions: coverage spirals, visiting orders");
  plan_cmd->require_subcommand(1);
  AddCoverageCommand(*plan_cmd, context);
  AddReinspectCommand(*plan_cmd, context);
  auto args = std::make_shared<TspArgs>();
  CLI::App* tsp = plan_cmd->add_subcommand(
      "tsp",
      "Solve a TSPLIB problem (TYPE TSP; EUC_2D, EUC_3D, MAN_, MAX_, CEIL_2D, GEO, ATT, "
      "EXPLICIT): exact (Held-Karp) up to --exact-max nodes, iterated 2-opt/Or-opt local search "
      "beyond, stopped at --time-limit");
  tsp->add_option("FILE", args->file,
                  "TSPLIB .tsp file: DIMENSION up to " + std::to_string(plan::kMaxTsplibNodes) +
                      " (a dense distance matrix), weights and coordinates up to +-" +
                      io::FormatDouble(plan::kMaxTsplibValue))
      ->required()
      ->check(CLI::ExistingFile);
  tsp->add_option("--time-limit", args->options.time_limit_s,
                  "Seconds the heuristic may search; then the best tour so far is printed")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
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
