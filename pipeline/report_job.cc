#include "pipeline/report_job.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/subprocess.h"
#include "pipeline/project.h"
#include "pipeline/report_parts.h"
#include "pipeline/report_pyramid.h"
#include "pipeline/report_site.h"

namespace flue::pipeline {
namespace fs = std::filesystem;
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void WriteText(const fs::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out.flush()) throw IoError(path.string() + ": cannot write");
}

// The pages, their scripts and OpenSeadragon, as embedded at build time.
void WriteSite(const fs::path& out) {
  if (ReportSiteFile("openseadragon.min.js") == nullptr)
    throw InputError(
        "this flue was built without OpenSeadragon, which every report carries: run "
        "scripts/setup.sh (it installs pipeline/report_site's npm package), then cmake and the "
        "build again");
  for (std::string_view name : ReportSiteFileNames()) WriteText(out / name, ReportSiteFile(name));
}

// The wall the project names, its pyramids, and the flight with poses.
ReportInputs ReadInputs(const ReportOptions& o, const io::ProjectDatabase& db,
                        ReportSummary& summary, nlohmann::json& problems) {
  ReportInputs in;
  in.options = &o;
  in.out_dir = o.out_dir;
  try {
    in.wall = ProjectWall(db, o.project);
    if (!in.wall->colour_dzi.empty()) in.colour = io::ReadDeepZoomInfo(in.wall->colour_dzi);
    if (!in.wall->deviation_dzi.empty())
      in.deviation = io::ReadDeepZoomInfo(in.wall->deviation_dzi);
    if (!in.colour && !in.deviation)
      AddProblem(summary, problems,
                 in.wall->folder +
                     ": the wall has no Deep Zoom layers (run `flue unwrap` without "
                     "--no-dzi): no wall to show");
  } catch (const InputError& e) {
    in.wall.reset();
    AddProblem(summary, problems, std::string("no wall: ") + e.what());
  }
  const auto inputs = db.Inputs();
  if (!inputs.contains("flight")) {
    in.flight_problem = "the project names no flight (flue project --flight DIR)";
  } else {
    try {
      io::DatasetOptions d;
      d.root = inputs.at("flight");
      if (inputs.contains("poses")) d.poses_path = inputs.at("poses");
      in.flight = io::LoadDataset(d);
      if (in.flight->trajectory.empty()) {
        in.flight.reset();
        in.flight_problem = d.root + ": the flight has no poses";
      }
    } catch (const InputError& e) {
      in.flight_problem = e.what();
    }
  }
  if (!in.flight_problem.empty())
    AddProblem(summary, problems, "no source images: " + in.flight_problem);
  return in;
}

// The levels carried, the layers' descriptions for the viewer, the overview.
nlohmann::json WallJson(const ReportInputs& in, ReportSummary& summary) {
  const io::WallImageGrid& wall = *in.wall;
  const ReportOptions& o = *in.options;
  nlohmann::json j = {{"width_px", wall.width_px},
                      {"height_px", wall.height_px},
                      {"mm_per_px", wall.mm_per_px},
                      {"u_min_m", wall.u_min_m},
                      {"v_min_m", wall.v_min_m},
                      {"v_max_m", wall.v_max_m},
                      {"radius_m", wall.axis.radius_m},
                      {"taper", wall.axis.taper},
                      {"deviation_range_mm", wall.deviation_range_mm}};
  const auto carry = [&](const io::DeepZoomInfo& dzi, const char* name) {
    const int level = CarriedLevel(dzi, wall.mm_per_px, o.max_zoom_mm_per_px);
    const std::string base = (fs::path(o.out_dir) / "wall" / name).string();
    summary.tiles += CopyDeepZoomLevels(dzi, level, base, o.progress);
    summary.levels = level + 1;
    summary.carried_mm_per_px = wall.mm_per_px / dzi.LevelScale(level);
    const Eigen::Vector2i size = dzi.LevelSize(level);
    j["layers"][name] = {{"url", std::string("wall/") + name + "_files/"},
                         {"dzi", std::string("wall/") + name + ".dzi"},
                         {"format", dzi.format},
                         {"tile_px", dzi.tile_px},
                         {"overlap", dzi.overlap},
                         {"width", size.x()},
                         {"height", size.y()}};
  };
  if (in.colour) carry(*in.colour, "colour");
  if (in.deviation) carry(*in.deviation, "deviation");
  j["carried_mm_per_px"] = summary.carried_mm_per_px;
  const fs::path legend = fs::path(wall.folder) / "deviation_legend.png";
  std::error_code ec;
  if (in.deviation && fs::exists(legend) &&
      fs::copy_file(legend, fs::path(o.out_dir) / "img/deviation_legend.png",
                    fs::copy_options::overwrite_existing, ec))
    j["legend"] = "img/deviation_legend.png";
  const io::DeepZoomInfo* any = in.colour ? &*in.colour : in.deviation ? &*in.deviation : nullptr;
  if (any != nullptr) {
    int level = 0;  // the finest level that fits the overview
    while (level < any->max_level &&
           any->LevelSize(level + 1).maxCoeff() <= std::max(o.overview_px, 1))
      ++level;
    const Eigen::Vector2i s = any->LevelSize(level);
    j["overview"] =
        WriteReportImage(in, "overview.jpg", DeepZoomRegion(*any, level, {0, 0, s.x(), s.y()}));
    j["overview_px"] = {s.x(), s.y()};
  }
  return j;
}

std::uintmax_t FolderBytes(const fs::path& dir) {
  std::uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) bytes += e.file_size();
  return bytes;
}

// print.html through headless Chromium's print-to-PDF.
std::string PrintPdf(const ReportOptions& o) {
  const fs::path out = fs::absolute(o.out_dir);
  const fs::path pdf = out / "report.pdf";
  const fs::path profile = out / ".chromium-profile";
  fs::remove(pdf);
  io::ProcessOptions p;
  p.argv = {o.chromium,
            "--headless",
            "--no-sandbox",  // as root (CI, containers) Chromium refuses to start with one
            "--disable-gpu",
            "--no-first-run",
            "--user-data-dir=" + profile.string(),
            "--no-pdf-header-footer",
            "--virtual-time-budget=20000",
            "--print-to-pdf=" + pdf.string(),
            "file://" + (out / "print.html").string()};
  p.log_path = (out / "chromium.log").string();
  const io::ProcessResult r = io::RunProcess(p, {}, [&] {
    return !o.progress || o.progress({"pdf", 0, 1});
  });
  std::error_code ec;
  fs::remove_all(profile, ec);
  if (!r.ok() || !fs::exists(pdf) || fs::file_size(pdf) == 0)
    throw IoError(pdf.string() + ": Chromium wrote no PDF (exit " + std::to_string(r.exit_code) +
                  ", see " + p.log_path + "): " + r.last_line);
  fs::remove(p.log_path, ec);
  return pdf.string();
}

}  // namespace

std::string ReportOptions::Check() const {
  if (project.empty()) return "no project given";
  if (out_dir.empty()) return "no output folder given (--out)";
  if (!(max_zoom_mm_per_px > 0)) return "--max-zoom must be positive (mm per pixel)";
  if (crop_px < 32 || crop_px > 4096) return "the crop size must be 32 to 4096 px";
  if (!(crop_margin_m >= 0)) return "the crop margin must not be negative";
  if (views_per_defect < 0) return "the source views per defect must not be negative";
  if (overview_px < 64) return "the overview must be at least 64 px";
  if (pdf && chromium.empty()) return "--pdf needs a Chromium (--chromium)";
  return {};
}

ReportSummary WriteReport(const ReportOptions& o) {
  if (const std::string e = o.Check(); !e.empty()) throw InputError("flue report: " + e);
  const auto start = std::chrono::steady_clock::now();
  if (o.pdf && o.chromium.find('/') == std::string::npos && io::FindProgram(o.chromium).empty())
    throw InputError(
        o.chromium +
        ": not found; --pdf prints with headless Chromium (Debian: apt-get install chromium)");
  const std::unique_ptr<io::ProjectDatabase> db = OpenProject(o.project);
  const fs::path out = o.out_dir;
  std::error_code ec;
  // An earlier report is replaced; any other folder's files are not touched.
  if (fs::is_directory(out) && !fs::is_empty(out) && !fs::exists(out / "data.js"))
    throw InputError(o.out_dir +
                     ": not empty and not a flue report; choose a new or empty folder (--out)");
  for (const char* old : {"wall", "img", "mission", "report.pdf"}) fs::remove_all(out / old, ec);
  fs::create_directories(out / "img", ec);
  if (ec) throw IoError(o.out_dir + ": cannot create (" + ec.message() + ")");
  WriteSite(out);

  ReportSummary summary;
  nlohmann::json problems = nlohmann::json::array();
  const ReportInputs in = ReadInputs(o, *db, summary, problems);
  nlohmann::json data = {
      {"title", fs::path(o.project).stem().string()},
      {"project", fs::path(o.project).filename().string()},
      {"flue_version", o.flue_version},
      {"created_unix_s",
       std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count()},
      {"max_zoom_mm_per_px", o.max_zoom_mm_per_px}};
  const auto pyramid_start = std::chrono::steady_clock::now();
  data["wall"] = in.wall ? WallJson(in, summary) : nlohmann::json();
  summary.has_wall = in.wall && (in.colour || in.deviation);
  summary.seconds_pyramid = SecondsSince(pyramid_start);
  const std::vector<io::DefectRecord> defects = db->Defects();
  summary.defects = defects.size();
  data["defects"] = DefectsJson(in, defects, summary);
  data["mission"] = MissionJson(in, defects);
  if (data["mission"].contains("problem"))
    summary.problems.push_back(data["mission"]["problem"].get<std::string>());
  data["flight"] = FlightJson(in, *db);
  data["coverage"] = CoverageJson(in);
  data["problems"] = problems;
  WriteText(out / "data.js", "window.FLUE_REPORT = " + data.dump(1) + ";\n");

  summary.index_html = (out / "index.html").string();
  if (o.pdf) {
    const auto pdf_start = std::chrono::steady_clock::now();
    summary.pdf = PrintPdf(o);
    summary.seconds_pdf = SecondsSince(pdf_start);
  }
  summary.bytes = FolderBytes(out);
  summary.seconds = SecondsSince(start);
  return summary;
}

nlohmann::json ToJson(const ReportSummary& s) {
  return {{"index_html", s.index_html},
          {"pdf", s.pdf},
          {"has_wall", s.has_wall},
          {"levels", s.levels},
          {"carried_mm_per_px", s.carried_mm_per_px},
          {"tiles", s.tiles},
          {"defects", s.defects},
          {"defects_outside", s.defects_outside},
          {"source_crops", s.source_crops},
          {"bytes", s.bytes},
          {"problems", s.problems},
          {"seconds", s.seconds},
          {"seconds_pyramid", s.seconds_pyramid},
          {"seconds_pdf", s.seconds_pdf}};
}

}  // namespace flue::pipeline
