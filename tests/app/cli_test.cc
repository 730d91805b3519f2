// The command line as a user meets it: exit codes 0 / 1 (--strict) / 2, messages
// that name the place, --json that parses, --help and --version.

#include <array>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sys/wait.h>

#include "io/mesh.h"
#include "io/tiled_tiff_reader.h"
#include "io/wall_file.h"
#include "pipeline/project.h"
#include "tests/support/flight_fixture.h"

namespace flue::app {
namespace {

namespace fs = std::filesystem;
using io::testing::TempDir;

using Result = io::testing::CommandResult;

Result RunCommand(const std::string& command_line, const TempDir& temp) {
  return io::testing::RunShell(command_line, temp);
}

// Runs flue with `args`.
Result Flue(const std::string& args, const TempDir& temp) {
  return RunCommand(std::string(FLUE_BINARY) + " " + args, temp);
}

TEST(Cli, VersionAndHelp) {
  TempDir temp;
  const Result version = Flue("--version", temp);
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out.rfind("flue ", 0), 0u) << version.out;
  const Result help = Flue("check --help", temp);
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--strict"), std::string::npos);
  EXPECT_NE(help.out.find("FLIGHT"), std::string::npos);
}

TEST(Cli, UnknownCommandOrBadOptionIsBadInput) {
  TempDir temp;
  EXPECT_EQ(Flue("fly-to-the-moon", temp).exit_code, 2);
  EXPECT_EQ(Flue("check", temp).exit_code, 2);  // FLIGHT missing
  EXPECT_EQ(Flue("check /tmp --stereo-tolerance 3", temp).exit_code, 2);
}

TEST(Cli, SimulateThenCheckIsClean) {
  TempDir temp;
  const Result sample =
      Flue("-q simulate --out " + (temp / "f") + " --frames 6 --size 64x40 --mesh-spacing 0", temp);
  ASSERT_EQ(sample.exit_code, 0) << sample.err;
  const Result check = Flue("check " + (temp / "f"), temp);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("6 pairs"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("0 error(s), 0 warning(s)"), std::string::npos);
  // Simulating into a non-empty folder is refused, nothing overwritten.
  const Result again = Flue("-q simulate --out " + (temp / "f"), temp);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("not empty"), std::string::npos) << again.err;
}

TEST(Cli, JsonReportParses) {
  TempDir temp;
  io::testing::CopyTinyFlight(temp.path() / "f");
  const Result check = Flue("-q check --json " + (temp / "f"), temp);
  ASSERT_EQ(check.exit_code, 0) << check.err;
  const auto json = nlohmann::json::parse(check.out);
  EXPECT_EQ(json["errors"], 0);
  EXPECT_EQ(json["stereo"]["pairs"], 8);
  EXPECT_EQ(json["cameras"][1]["name"], "cam1");
}

TEST(Cli, BrokenFlightExitsTwoAndNamesThePlace) {
  TempDir temp;
  io::testing::CopyTinyFlight(temp.path() / "f");
  fs::remove(temp.path() / "f/mav0/cam1/data/1700000000300000000.png");
  const Result check = Flue("-q check " + (temp / "f"), temp);
  EXPECT_EQ(check.exit_code, 2);
  EXPECT_NE(check.out.find("error: mav0/cam1/data/1700000000300000000.png (data.csv:5): missing"),
            std::string::npos)
      << check.out;
  const Result json = Flue("-q check --json " + (temp / "f"), temp);
  EXPECT_EQ(json.exit_code, 2);
  EXPECT_EQ(nlohmann::json::parse(json.out)["errors"], 1);
}

TEST(Cli, WarningsFailOnlyWithStrict) {
  TempDir temp;
  io::testing::CopyTinyFlight(temp.path() / "f");
  io::testing::WriteFile(temp / "f/mav0/cam0/data/stray.png", "x");
  EXPECT_EQ(Flue("-q check " + (temp / "f"), temp).exit_code, 0);
  const Result strict = Flue("-q check --strict " + (temp / "f"), temp);
  EXPECT_EQ(strict.exit_code, 1);
  EXPECT_NE(strict.out.find("warning: mav0/cam0/data: 1 file(s) not named in data.csv"),
            std::string::npos)
      << strict.out;
}

TEST(Cli, MissingFlightIsBadInput) {
  TempDir temp;
  const Result check = Flue("check " + (temp / "nothing-here"), temp);
  EXPECT_EQ(check.exit_code, 2);
  EXPECT_NE(check.out.find("is not a folder"), std::string::npos) << check.out;
}

}  // namespace
}  // namespace flue::app

namespace flue::app {
namespace {

TEST(Cli, PlanTspSolvesATsplibFileAndWritesItsTour) {
  io::testing::TempDir temp;
  const std::string file = std::string(FLUE_TSP_DATA) + "/ulysses16.tsp";
  const Result r = Flue("-q plan tsp --json --tour " + (temp / "u.tour") + " " + file, temp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["length"], 6859.0);
  EXPECT_EQ(json["optimal"], true);
  EXPECT_NE(io::testing::ReadFile(temp / "u.tour").find("TOUR_SECTION\n1\n"), std::string::npos);
  io::testing::WriteFile(temp / "bad.tsp",
                         "NAME: x\nTYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n"
                         "NODE_COORD_SECTION\n1 0 0\n2 a b\n");
  const Result bad = Flue("-q plan tsp " + (temp / "bad.tsp"), temp);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.tsp:7: expected 'node x y'"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace flue::app

namespace flue::app {
namespace {

TEST(Cli, PlanCoverageWritesOnePlanPerFlight) {
  io::testing::TempDir temp;
  const Result r =
      Flue("-q plan coverage --out " + (temp / "cov") + " --height 40 --flight-time 60", temp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(io::testing::ReadFile(temp / "cov/coverage.json"));
  const std::size_t flights = summary["flights"].size();
  EXPECT_GT(flights, 1u);
  for (std::size_t i = 1; i <= flights; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "cov/flight_%02zu.plan", i);
    const auto plan = nlohmann::json::parse(io::testing::ReadFile(temp / name));
    EXPECT_EQ(plan["fileType"], "Plan");
    EXPECT_GT(plan["mission"]["items"].size(), 3u);
  }
  const Result bad = Flue("-q plan coverage --out " + (temp / "x") + " --standoff 3", temp);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("standoff must leave 0.2 m"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace flue::app

namespace flue::app {
namespace {

TEST(Cli, PlanReinspectOrdersTheDefectsAndNamesOneOffTheWall) {
  io::testing::TempDir temp;
  io::testing::WriteFile(temp / "d.json",
                         "{\"defects\": [{\"id\": 3, \"position_m\": [2.7, 0.0, 5.0]},"
                         " {\"id\": 8, \"position_m\": [0.0, -2.7, 9.0]},"
                         " {\"id\": 9, \"position_m\": [-2.7, 0.0, 2.0]}]}");
  const Result r = Flue("-q plan reinspect " + (temp / "d.json") + " --out " + (temp / "r"), temp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(io::testing::ReadFile(temp / "r/reinspection.json"));
  EXPECT_EQ(summary["poses"].size(), 3u);
  EXPECT_EQ(summary["optimal"], true);
  const auto plan = nlohmann::json::parse(io::testing::ReadFile(temp / "r/reinspect.plan"));
  EXPECT_EQ(plan["mission"]["items"].size(), 6u);  // takeoff, start, 3 poses, land
  io::testing::WriteFile(temp / "bad.json",
                         "{\"defects\": [{\"id\": 4, \"position_m\": [1.0, 0.0, 5.0]}]}");
  const Result bad =
      Flue("-q plan reinspect " + (temp / "bad.json") + " --out " + (temp / "b"), temp);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("defect 4 at (1, 0, 5) m is not on the wall"), std::string::npos)
      << bad.err;
  EXPECT_FALSE(std::filesystem::exists(temp.path() / "b" / "reinspect.plan"));
}

}  // namespace
}  // namespace flue::app

namespace flue::app {
namespace {

// What flue-review writes, by command: a project on an unwrapped mock-up wall,
// defects added, listed, changed, removed and restored, then exported in the
// chimney frame and planned for reinspection.
TEST(Cli, ProjectDefectsRoundTripIntoAReinspectionPlan) {
  io::testing::TempDir temp;
  ASSERT_EQ(Flue("-q simulate --preset mockup --out " + (temp / "f") +
                     " --frames 2 --size 64x40 --mesh-spacing 0.05",
                 temp)
                .exit_code,
            0);
  ASSERT_EQ(Flue("-q unwrap " + (temp / "f/ground_truth/mesh.ply") + " --out " + (temp / "w") +
                     " --mm-per-px 20 --no-dzi",
                 temp)
                .exit_code,
            0);
  const std::string db = temp / "p/project.db";
  std::filesystem::create_directories(temp.path() / "p");
  const Result none = Flue("defects list " + db, temp);
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("no such project"), std::string::npos) << none.err;
  const Result project =
      Flue("project " + db + " --wall " + (temp / "w") + " --flight " + (temp / "f") + " --poses " +
               (temp / "f/ground_truth/trajectory.csv"),
           temp);
  ASSERT_EQ(project.exit_code, 0) << project.err;
  EXPECT_NE(project.out.find("wall"), std::string::npos) << project.out;
  const Result bad_wall = Flue("project " + db + " --wall " + (temp / "f"), temp);
  EXPECT_EQ(bad_wall.exit_code, 2);
  EXPECT_NE(bad_wall.err.find("wall.json"), std::string::npos) << bad_wall.err;

  // A quarter turn round the 1.8 m mock-up, 2 m up; a box 1 m further round.
  const double r = 1.8 * 1.0270;  // the octagon's mean radius is a little over its inradius
  const std::string u1 = std::to_string(M_PI / 2 * r), u2 = std::to_string(M_PI / 2 * r + 1);
  const Result a = Flue("defects add " + db + " --u " + u1 +
                            " --v 2.0 --category crack --severity 4 --note 'hairline crack'",
                        temp);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, "defect 1 added\n");
  ASSERT_EQ(Flue("defects add " + db + " --u " + u2 +
                     " --v 3.0 --box 0.3x0.15 --category "
                     "missing_brick",
                 temp)
                .exit_code,
            0);
  const Result bad = Flue("defects add " + db + " --u 1 --v 1 --category scratch", temp);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("unknown defect category 'scratch'"), std::string::npos) << bad.err;
  EXPECT_EQ(bad.out, "");
  EXPECT_EQ(Flue("defects add " + db + " --u 1 --v 1 --box 0.3", temp).exit_code, 2);

  EXPECT_EQ(Flue("defects rm " + db + " 1", temp).exit_code, 0);
  auto listed = nlohmann::json::parse(Flue("defects list --json " + db, temp).out);
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0]["id"], 2);
  EXPECT_EQ(Flue("defects restore " + db + " 1", temp).exit_code, 0);
  EXPECT_EQ(Flue("defects set " + db + " 2 --severity 5 --note 'two bricks'", temp).exit_code, 0);
  EXPECT_EQ(Flue("defects rm " + db + " 9", temp).exit_code, 2);
  listed = nlohmann::json::parse(Flue("defects list --json --min-severity 5 " + db, temp).out);
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0]["note"], "two bricks");
  EXPECT_EQ(listed[0]["box_m"][0], 0.3);
  const Result table = Flue("defects list " + db, temp);
  EXPECT_NE(table.out.find("hairline crack"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("2 defect(s)"), std::string::npos) << table.out;

  ASSERT_EQ(Flue("defects export " + db + " --out " + (temp / "defects.json"), temp).exit_code, 0);
  const auto exported = nlohmann::json::parse(io::testing::ReadFile(temp / "defects.json"));
  ASSERT_EQ(exported["defects"].size(), 2u);
  const auto& p = exported["defects"][0]["position_m"];
  // Round the axis by a quarter turn: on +y of the wall's frame, 2 m up.
  EXPECT_NEAR(p[0].get<double>(), 0, 0.05);
  EXPECT_NEAR(p[1].get<double>(), r, 0.1);
  EXPECT_NEAR(p[2].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(exported["defects"][0]["theta_deg"].get<double>(), 90, 3);
  const Result plan =
      Flue("-q plan reinspect " + (temp / "defects.json") + " --out " + (temp / "r") +
               " --octagonal --inradius-bottom 1.8 --inradius-top 1.8 --height "
               "4.4 --standoff 1.0 --margin 0.4 --start 0,0,0.5",
           temp);
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_EQ(
      nlohmann::json::parse(io::testing::ReadFile(temp / "r/reinspection.json"))["poses"].size(),
      2u);
  // The project itself plans the same (no export step).
  const Result direct =
      Flue("-q plan reinspect " + db + " --out " + (temp / "r2") + " --min-severity 5" +
               " --octagonal --inradius-bottom 1.8 --inradius-top 1.8 --height 4.4 --standoff 1.0 "
               "--margin 0.4 --start 0,0,0.5",
           temp);
  ASSERT_EQ(direct.exit_code, 0) << direct.err;
  const auto only = nlohmann::json::parse(io::testing::ReadFile(temp / "r2/reinspection.json"));
  ASSERT_EQ(only["poses"].size(), 1u);  // severity 5 only
  EXPECT_EQ(only["poses"][0]["defect_id"], 2);

  // Without a chimney given, the project's own: the wall's fitted one, as
  // flue-review plans it. It is the mock-up's (1.8 m inradius, 4.4 m high),
  // and the plan is the one made with those numbers given.
  const std::string common =
      " --min-severity 5 --octagonal --standoff 1.0 --margin 0.4 --start 0,0,0.5";
  ASSERT_EQ(Flue("-q plan reinspect " + db + " --out " + (temp / "r3") + common, temp).exit_code,
            0);
  const io::ChimneyGeometry fitted =
      pipeline::ChimneyFromWall(io::ReadWallFile(temp / "w"), io::ChimneySection::kOctagonal);
  EXPECT_NEAR(fitted.inradius_bottom_m, 1.8, 0.02);
  EXPECT_NEAR(fitted.inradius_top_m, 1.8, 0.02);
  EXPECT_NEAR(fitted.height_m, 4.4, 0.1);
  char given[200];
  std::snprintf(given, sizeof given, " --inradius-bottom %.17g --inradius-top %.17g --height %.17g",
                fitted.inradius_bottom_m, fitted.inradius_top_m, fitted.height_m);
  ASSERT_EQ(
      Flue("-q plan reinspect " + db + " --out " + (temp / "r4") + common + given, temp).exit_code,
      0);
  EXPECT_EQ(io::testing::ReadFile(temp / "r3/reinspection.json"),
            io::testing::ReadFile(temp / "r4/reinspection.json"));
  EXPECT_EQ(io::testing::ReadFile(temp / "r3/reinspect.plan"),
            io::testing::ReadFile(temp / "r4/reinspect.plan"));
}

TEST(Cli, MissionUploadToNobodyFailsClearly) {
  io::testing::TempDir temp;
  io::testing::WriteFile(temp / "d.json",
                         "{\"defects\": [{\"id\": 3, \"position_m\": [2.7, 0.0, 5.0]}]}");
  ASSERT_EQ(
      Flue("-q plan reinspect " + (temp / "d.json") + " --out " + (temp / "r"), temp).exit_code, 0);
  // Port 9 (discard) on loopback: nothing answers MAVLink there.
  const Result r = Flue("-q mission upload " + (temp / "r/reinspect.plan") +
                            " --to udp:127.0.0.1:9 --timeout-ms 50 --retries 1",
                        temp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no answer from system 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing was uploaded"), std::string::npos) << r.err;
  EXPECT_EQ(
      Flue("-q mission upload " + (temp / "r/reinspect.plan") + " --to tcp:x:1", temp).exit_code,
      2);
}

TEST(Cli, UnwrapWritesTheWallLayersAndReusesAnAxis) {
  TempDir temp;
  const Result sample = Flue("-q simulate --preset mockup --out " + (temp / "f") +
                                 " --frames 2 --size 64x40 --mesh-spacing 0.05",
                             temp);
  ASSERT_EQ(sample.exit_code, 0) << sample.err;
  const std::string mesh = temp / "f/ground_truth/mesh.ply";
  const Result unwrap =
      Flue("-q unwrap " + mesh + " --out " + (temp / "w") + " --mm-per-px 20", temp);
  ASSERT_EQ(unwrap.exit_code, 0) << unwrap.err;
  EXPECT_NE(unwrap.out.find("wall.json"), std::string::npos) << unwrap.out;
  for (const char* file : {"colour.tif", "deviation_mm.tif", "colour.dzi", "deviation.dzi",
                           "deviation_legend.png", "colour_files/0/0_0.jpg"})
    EXPECT_TRUE(fs::exists(temp.path() / "w" / file)) << file;
  const nlohmann::json wall = nlohmann::json::parse(io::testing::ReadFile(temp / "w/wall.json"));
  EXPECT_DOUBLE_EQ(wall.at("mm_per_px").get<double>(), 20.0);
  EXPECT_NEAR(wall.at("axis").at("radius_m").get<double>(), 1.85, 0.05);  // octagon, 1.8 m inradius
  // GDAL (QGIS) and libvips open both layers, overviews and no-data included.
  const std::string width = std::to_string(wall.at("width_px").get<int>());
  const std::string height = std::to_string(wall.at("height_px").get<int>());
  const Result gdal = RunCommand("gdalinfo " + (temp / "w/colour.tif"), temp);
  ASSERT_EQ(gdal.exit_code, 0) << "gdalinfo (gdal-bin, installed by scripts/setup.sh): "
                               << gdal.err;
  EXPECT_NE(gdal.out.find("Size is " + width + ", " + height), std::string::npos) << gdal.out;
  EXPECT_NE(gdal.out.find("Overviews:"), std::string::npos) << gdal.out;
  const Result gdal_float = RunCommand("gdalinfo " + (temp / "w/deviation_mm.tif"), temp);
  EXPECT_NE(gdal_float.out.find("Type=Float32"), std::string::npos) << gdal_float.out;
  EXPECT_NE(gdal_float.out.find("NoData Value=nan"), std::string::npos) << gdal_float.out;
  const Result vips = RunCommand("vipsheader " + (temp / "w/colour.tif"), temp);
  ASSERT_EQ(vips.exit_code, 0) << "vipsheader (libvips-tools): " << vips.err;
  EXPECT_NE(vips.out.find(width + "x" + height + " uchar, 3 bands"), std::string::npos) << vips.out;
  // The same axis again at a width in pixels.
  // An OBJ with a texture (as flue fast's mesh_textured.obj): colour from it.
  {
    const io::Mesh ply = io::ReadPly(mesh);
    std::string obj = "mtllib wall.mtl\nusemtl wall\n";
    for (const Eigen::Vector3f& v : ply.vertices)
      obj += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " +
             std::to_string(v.z()) + "\n";
    obj += "vt 0.5 0.5\n";
    for (const Eigen::Vector3i& f : ply.faces)
      obj += "f " + std::to_string(f[0] + 1) + "/1 " + std::to_string(f[1] + 1) + "/1 " +
             std::to_string(f[2] + 1) + "/1\n";
    io::testing::WriteFile(temp / "f/wall.obj", obj);
    io::testing::WriteFile(temp / "f/wall.mtl",
                           "newmtl wall\nmap_Kd ground_truth/vignetting_cam0.png\n");
    const Result textured = Flue("-q unwrap " + (temp / "f/wall.obj") + " --out " + (temp / "wt") +
                                     " --mm-per-px 20 --no-dzi",
                                 temp);
    ASSERT_EQ(textured.exit_code, 0) << textured.err;
    const nlohmann::json j = nlohmann::json::parse(io::testing::ReadFile(temp / "wt/wall.json"));
    EXPECT_EQ(j.at("mesh").at("texture").get<std::string>(),
              (temp.path() / "f/ground_truth/vignetting_cam0.png").string());
    io::testing::WriteFile(temp / "f/wall.mtl", "newmtl wall\nmap_Kd gone.png\n");
    const Result missing =
        Flue("-q unwrap " + (temp / "f/wall.obj") + " --out " + (temp / "wm"), temp);
    EXPECT_EQ(missing.exit_code, 2);
    EXPECT_NE(missing.err.find("gone.png does not exist"), std::string::npos) << missing.err;
  }
  const Result again = Flue("-q unwrap " + mesh + " --out " + (temp / "w2") +
                                " --width 300 --axis-from " + (temp / "w/wall.json") + " --no-dzi",
                            temp);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const nlohmann::json wall2 = nlohmann::json::parse(io::testing::ReadFile(temp / "w2/wall.json"));
  EXPECT_EQ(wall2.at("width_px").get<int>(), 300);
  EXPECT_TRUE(wall2.at("fit").at("given").get<bool>());
  EXPECT_DOUBLE_EQ(wall2.at("axis").at("radius_m").get<double>(),
                   wall.at("axis").at("radius_m").get<double>());
  EXPECT_FALSE(fs::exists(temp.path() / "w2/colour.dzi"));
  // The desktop path: GLFW under a virtual display renders the same wall.
  const Result glfw =
      RunCommand("xvfb-run -a -s '-noreset' " + std::string(FLUE_BINARY) + " -q unwrap " + mesh +
                     " --out " + (temp / "w3") + " --mm-per-px 20 --no-dzi --gl glfw",
                 temp);
  ASSERT_EQ(glfw.exit_code, 0) << "xvfb-run (xvfb, installed by scripts/setup.sh): " << glfw.err;
  const nlohmann::json wall3 = nlohmann::json::parse(io::testing::ReadFile(temp / "w3/wall.json"));
  EXPECT_EQ(wall3.at("render").at("backend").get<std::string>(), "glfw");
  io::TiledTiffReader osmesa_layer(temp / "w/deviation_mm.tif"),
      glfw_layer(temp / "w3/deviation_mm.tif");
  const cv::Rect all({}, osmesa_layer.LevelSize(0));
  const cv::Mat a = osmesa_layer.ReadRegion(0, all), b = glfw_layer.ReadRegion(0, all);
  EXPECT_EQ(cv::countNonZero(cv::abs(a - b) > 0.01), 0);
  EXPECT_EQ(cv::countNonZero(a != a), cv::countNonZero(b != b));  // the same holes (NaN)

  // Bad input: no such mesh, not a PLY, both scales.
  const Result missing = Flue("unwrap " + (temp / "none.ply") + " --out " + (temp / "x"), temp);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.ply"), std::string::npos) << missing.err;
  io::testing::WriteFile(temp / "bad.ply",
                         "ply\nformat binary_little_endian 1.0\nelement vertex 5\n");
  const Result bad = Flue("unwrap " + (temp / "bad.ply") + " --out " + (temp / "x"), temp);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.ply"), std::string::npos) << bad.err;
  EXPECT_EQ(Flue("unwrap " + mesh + " --out " + (temp / "x") + " --width 100 --mm-per-px 2", temp)
                .exit_code,
            2);
}

TEST(Cli, FastReconstructionWritesTrajectoryMapAndAModelColmapReads) {
  TempDir temp;
  const Result sample = Flue("-q simulate --preset mockup --out " + (temp / "f") +
                                 " --frames 16 --size 640x400 --mesh-spacing 0",
                             temp);
  ASSERT_EQ(sample.exit_code, 0) << sample.err;
  const Result fast = Flue("-q fast " + (temp / "f") + " --out " + (temp / "fast") + " --truth " +
                               (temp / "f/ground_truth/trajectory.csv"),
                           temp);
  ASSERT_EQ(fast.exit_code, 0) << fast.err;
  for (const char* file :
       {"trajectory.tum", "trajectory.csv", "map_points.ply", "mesh.ply", "mesh_textured.obj",
        "mesh_textured.mtl", "mesh_textured.png", "summary.json", "sparse/cameras.txt",
        "sparse/images.txt", "sparse/points3D.txt"})
    EXPECT_TRUE(fs::exists(temp.path() / "fast" / file)) << file;
  const nlohmann::json summary =
      nlohmann::json::parse(io::testing::ReadFile(temp / "fast/summary.json"));
  const int keyframes = summary.at("keyframes").get<int>();
  EXPECT_GE(keyframes, 5);
  EXPECT_EQ(summary.at("bundle_adjustment").size(), 3u);
  // Nearly every face of the mesh found a keyframe that saw it whole.
  EXPECT_GE(summary.at("texture").at("textured_faces").get<double>(),
            0.95 * summary.at("mesh").at("faces").get<double>());
  EXPECT_LT(summary.at("ate_m").at("refined").get<double>(),
            summary.at("ate_m").at("onboard").get<double>());
  // COLMAP itself reads the sparse model: every keyframe's two images registered.
  const Result colmap = RunCommand("colmap model_analyzer --path " + (temp / "fast/sparse"), temp);
  ASSERT_EQ(colmap.exit_code, 0) << "colmap (installed by scripts/setup.sh): " << colmap.err;
  const std::string report = colmap.out + colmap.err;
  EXPECT_NE(report.find("Registered images: " + std::to_string(2 * keyframes)), std::string::npos)
      << report;
  // A flight without poses is tracked by stereo + IMU, and summary.json says so ...
  fs::rename(temp.path() / "f/poses.csv", temp.path() / "poses.csv.away");
  fs::rename(temp.path() / "f/poses.tum", temp.path() / "poses.tum.away");
  const Result no_poses = Flue("-q fast " + (temp / "f") + " --out " + (temp / "fast2"), temp);
  ASSERT_EQ(no_poses.exit_code, 0) << no_poses.err;
  const nlohmann::json tracked =
      nlohmann::json::parse(io::testing::ReadFile(temp / "fast2/summary.json"));
  EXPECT_EQ(tracked.at("prior"), "imu+stereo tracking");
  EXPECT_EQ(tracked.at("poses_file"), "");
  // ... EuRoC's ground truth is never taken as the prior ...
  const fs::path euroc_truth = temp.path() / "f/mav0/state_groundtruth_estimate0/data.csv";
  fs::create_directories(euroc_truth.parent_path());
  fs::copy_file(temp.path() / "f/ground_truth/trajectory.csv", euroc_truth);
  fs::rename(temp.path() / "f/mav0/imu0", temp.path() / "imu0.away");
  const Result truth_only = Flue("fast " + (temp / "f") + " --out " + (temp / "fast2"), temp);
  // ... and with neither poses nor an IMU it is a clear error, exit 2.
  EXPECT_EQ(truth_only.exit_code, 2);
  EXPECT_NE(truth_only.err.find("neither poses nor an IMU"), std::string::npos) << truth_only.err;
  fs::rename(temp.path() / "imu0.away", temp.path() / "f/mav0/imu0");
  // ... but it is the default --truth, and flue check names both files.
  fs::rename(temp.path() / "poses.csv.away", temp.path() / "f/poses.csv");
  const auto check =
      nlohmann::json::parse(Flue("-q check --json --no-images " + (temp / "f"), temp).out);
  EXPECT_EQ(check.at("poses_file"), "poses.csv");
  EXPECT_EQ(check.at("ground_truth").at("file"), "mav0/state_groundtruth_estimate0/data.csv");
  const Result by_default = Flue("-q fast " + (temp / "f") + " --out " + (temp / "fast3"), temp);
  ASSERT_EQ(by_default.exit_code, 0) << by_default.err;
  const nlohmann::json again =
      nlohmann::json::parse(io::testing::ReadFile(temp / "fast3/summary.json"));
  EXPECT_EQ(again.at("poses_file"), "poses.csv");
  EXPECT_EQ(again.at("truth_file"), "mav0/state_groundtruth_estimate0/data.csv");
  EXPECT_LT(again.at("ate_m").at("refined").get<double>(),
            again.at("ate_m").at("onboard").get<double>());
}

}  // namespace
}  // namespace flue::app
