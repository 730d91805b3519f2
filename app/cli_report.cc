// flue report PROJECT --out DIR [--max-zoom MM] [--pdf]: the project as a
// self-contained web report (and PDF) for the chimney's owner and engineer.

#include <cstdio>
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "app/review/review_model.h"
#include "app/version.h"
#include "pipeline/report_job.h"

namespace flue::app {
namespace {

// The review GUI's choice of source images, so that both show the same ones.
std::vector<pipeline::ReportSourceView> ViewsOf(const io::Dataset& flight,
                                                const Eigen::Vector3d& point,
                                                const Eigen::Vector3d& inward_normal) {
  std::vector<pipeline::ReportSourceView> views;
  for (const review::SourceView& v : review::ImagesSeeing(flight, point, inward_normal))
    views.push_back({v.path, v.pixel, v.angle_deg, v.distance_m});
  return views;
}

}  // namespace

void AddReportCommand(CLI::App& app, CommandContext& context) {
  auto o = std::make_shared<pipeline::ReportOptions>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Write a project's inspection report: a static web site (opens from disk, offline) with "
      "the wall in a deep-zoom viewer, every defect drawn and tabled with crops of the wall and "
      "of the source images, the flight, the coverage and the reinspection mission; --pdf "
      "also prints it with headless Chromium.");
  cmd->add_option("PROJECT", o->project, "Review project (SQLite, `flue project`)")->required();
  cmd->add_option("--out", o->out_dir, "Output folder (index.html, report.pdf, ...)")->required();
  cmd->add_option("--max-zoom", o->max_zoom_mm_per_px,
                  "Finest wall level carried, mm per pixel (bounds the report's size)")
      ->capture_default_str();
  cmd->add_flag("--pdf", o->pdf, "Also write report.pdf (headless Chromium)");
  cmd->add_option("--chromium", o->chromium, "Chromium to print the PDF with")
      ->capture_default_str();
  cmd->add_option("--views", o->views_per_defect, "Source image crops per defect")
      ->capture_default_str();
  cmd->add_flag("--json", *json, "Print the summary as JSON");
  cmd->callback([=, &context] {
    context.run = [=, &context] {
      o->flue_version = kVersion;
      o->find_views = ViewsOf;
      o->progress = context.progress->Callback();
      const pipeline::ReportSummary s = pipeline::WriteReport(*o);
      context.progress->Finish();
      if (*json) {
        std::cout << pipeline::ToJson(s).dump(2) << "\n";
        return kExitOk;
      }
      for (const std::string& p : s.problems) std::cout << "  note: " << p << "\n";
      std::printf("report: %zu defect(s) (%zu off the wall), %zu source crop(s), ", s.defects,
                  s.defects_outside, s.source_crops);
      if (s.has_wall)
        std::printf("wall to %.3g mm/px (%d levels, %zu tiles), ", s.carried_mm_per_px, s.levels,
                    s.tiles);
      else
        std::printf("no wall, ");
      std::printf("%.1f MB in %.1f s: %s%s%s\n", s.bytes / 1e6, s.seconds, s.index_html.c_str(),
                  s.pdf.empty() ? "" : ", ", s.pdf.c_str());
      return kExitOk;
    };
  });
}

}  // namespace flue::app
