// Issue 28's numbered cases, each with the input that once crashed, hung or
// lied: the real flue binary must exit 2, name the file (and line or field),
// and write nothing.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include "tests/support/flight_fixture.h"

namespace flue::app {
namespace {

namespace fs = std::filesystem;
using io::testing::TempDir;
using Result = io::testing::CommandResult;

Result Flue(const std::string& args, const TempDir& temp) {
  return io::testing::RunShell(std::string(FLUE_BINARY) + " -q " + args, temp);
}

// Exit 2 with every `parts` in stderr, and no "internal error".
void ExpectBadInput(const Result& r, const std::vector<std::string>& parts) {
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  for (const std::string& part : parts) EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
}

const std::string kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n";

// Case 1: OBJ face indices past the file's vertices or texture coordinates,
// or beyond int (tinyobjloader wrapped it).
TEST(BadInput, ObjFaceIndicesOutOfRangeAreRefusedByLine) {
  TempDir temp;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"f 1/100000000 2/1 3/1", "texture coordinate (vt) 100000000, but the file has 1"},
      {"f 1/2 2/1 3/1", "texture coordinate (vt) 2, but the file has 1"},
      {"f 99999999999999999999/1 2/1 3/1", "vertex 99999999999999999999"},
      {"f 1/1 2/1 -4/1", "vertex -4, but the file has 3 before this line"},
      {"f 1/1 2/1 0/1", "vertex 0"}};
  for (const auto& [face, message] : cases) {
    io::testing::WriteFile(temp / "a.obj", kTriangle + face + "\n");
    ExpectBadInput(Flue("unwrap " + (temp / "a.obj") + " --out " + (temp / "out"), temp),
                   {temp / "a.obj:5: face refers to " + message});
    EXPECT_FALSE(fs::exists(temp.path() / "out")) << face;
  }
}

std::string PlyHeader(const std::string& vertex_count) {
  return "ply\nformat ascii 1.0\nelement vertex " + vertex_count +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n";
}

// Case 2 and the one rule for counts: a PLY count that is not a count, or that
// the file's bytes cannot hold, is refused at its header line (it once divided
// by a stride of 0, and sized arrays by 10^9).
TEST(BadInput, PlyCountsMustBeCountsTheFileHolds) {
  TempDir temp;
  const std::string data = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  for (const std::string count : {"-1", "18446744073709551615", "1e3"}) {
    io::testing::WriteFile(temp / "m.ply", PlyHeader(count) + data);
    ExpectBadInput(Flue("unwrap " + (temp / "m.ply") + " --out " + (temp / "out"), temp),
                   {temp / "m.ply:3: element vertex declares '" + count + "' items"});
  }
  io::testing::WriteFile(temp / "m.ply", PlyHeader("1000000000") + data);
  ExpectBadInput(Flue("unwrap " + (temp / "m.ply") + " --out " + (temp / "out"), temp),
                 {temp / "m.ply:3: element vertex declares 1000000000 items",
                  "the file holds 26 bytes after its header"});
  EXPECT_FALSE(fs::exists(temp.path() / "out"));
}

// An ascii PLY cylinder (radius 1 m, 2.2 m high, 24 x 12 vertices) whose last
// face is `last_face`: the axis fits, and the face pass meets the bad face.
std::string Cylinder(const std::string& last_face) {
  const int around = 24, rows = 12;
  std::ostringstream vertices, faces;
  int face_count = 0;
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < around; ++k) {
      const double a = 2 * M_PI * k / around;
      vertices << std::cos(a) << " " << std::sin(a) << " " << 0.2 * r << "\n";
      if (r + 1 == rows) continue;
      const int i = r * around + k, j = r * around + (k + 1) % around;
      faces << "3 " << i << " " << j << " " << j + around << "\n3 " << i << " " << j + around << " "
            << i + around << "\n";
      face_count += 2;
    }
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(around * rows) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         std::to_string(face_count + 1) + "\nproperty list uchar int vertex_indices\nend_header\n" +
         vertices.str() + faces.str() + last_face + "\n";
}

// Case 13: the mesh messages name the mesh.
TEST(BadInput, MeshMessagesNameTheFile) {
  TempDir temp;
  io::testing::WriteFile(temp / "a.obj", kTriangle + "f 1/1 2/1 3/1\n");
  ExpectBadInput(Flue("unwrap " + (temp / "a.obj") + " --out " + (temp / "out"), temp),
                 {temp / "a.obj: the axis fit needs at least 20 wall points"});
  io::testing::WriteFile(temp / "e.ply",
                         "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                         "property float y\nproperty float z\nend_header\n");
  ExpectBadInput(Flue("unwrap " + (temp / "e.ply") + " --out " + (temp / "out"), temp),
                 {temp / "e.ply: the mesh to unwrap is empty"});
  io::testing::WriteFile(temp / "c.ply", Cylinder("3 0 1 9999"));
  ExpectBadInput(Flue("unwrap " + (temp / "c.ply") + " --out " + (temp / "out"), temp),
                 {temp / "c.ply: face 528 refers to a vertex that does not exist (the mesh has "
                         "288 vertices)"});
  EXPECT_FALSE(fs::exists(temp.path() / "out"));  // made for the face pass, removed
  io::testing::WriteFile(temp / "c.ply", Cylinder("3 0 1 1e20"));
  ExpectBadInput(Flue("unwrap " + (temp / "c.ply") + " --out " + (temp / "out"), temp),
                 {temp / "c.ply: face 528 has vertex index 1e+20, which is not an index"});
  EXPECT_FALSE(fs::exists(temp.path() / "out"));
  // The cylinder itself unwraps: the messages above are the bad faces'.
  io::testing::WriteFile(temp / "c.ply", Cylinder("3 0 1 2"));
  const Result good = Flue(
      "unwrap " + (temp / "c.ply") + " --out " + (temp / "out") + " --mm-per-px 20 --no-dzi", temp);
  EXPECT_EQ(good.exit_code, 0) << good.err;
}

const std::string kThreeNodes =
    "NAME: x\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_2D\n"
    "NODE_COORD_SECTION\n1 0 0\n2 1 0\n3 0 1\n";

Result PlanTsp(const std::string& body, const TempDir& temp, const std::string& flags = "") {
  io::testing::WriteFile(temp / "x.tsp", body);
  return Flue("plan tsp " + flags + " --tour " + (temp / "x.tour") + " " + (temp / "x.tsp"), temp);
}

// Case 3: DIMENSION again after the data (it read past the coordinates, or
// solved the first one), a dimension the file cannot back.
TEST(BadInput, TsplibDimensionOnceAndBeforeTheData) {
  TempDir temp;
  ExpectBadInput(PlanTsp(kThreeNodes + "DIMENSION : 20000\nEOF\n", temp),
                 {temp / "x.tsp:9: DIMENSION given again (first on line 3)"});
  ExpectBadInput(PlanTsp("NAME: x\nTYPE: TSP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                         "EDGE_WEIGHT_FORMAT: UPPER_ROW\nEDGE_WEIGHT_SECTION\n1 2 3 4 5 6\n"
                         "EDGE_WEIGHT_FORMAT: FULL_MATRIX\nEOF\n",
                         temp),
                 {temp / "x.tsp:8: EDGE_WEIGHT_FORMAT given again"});
  ExpectBadInput(PlanTsp("NAME: x\nTYPE: TSP\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_SECTION\n"
                         "1 2 3\nDIMENSION: 3\nEOF\n",
                         temp),
                 {temp / "x.tsp:4: EDGE_WEIGHT_SECTION before DIMENSION"});
  ExpectBadInput(
      PlanTsp("NAME: x\nTYPE: TSP\nDIMENSION: 100000\nEDGE_WEIGHT_TYPE: EXPLICIT\n", temp),
      {temp / "x.tsp:3: DIMENSION '100000' is not a node count in 1..10000"});
  // 10,000 nodes declared, six numbers given: counted before the matrix is made.
  ExpectBadInput(PlanTsp("NAME: x\nTYPE: TSP\nDIMENSION: 10000\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                         "EDGE_WEIGHT_FORMAT: UPPER_ROW\nEDGE_WEIGHT_SECTION\n1 2 3 4 5 6\nEOF\n",
                         temp),
                 {temp / "x.tsp:6: EDGE_WEIGHT_SECTION holds 6 numbers: too few numbers for "
                         "UPPER_ROW over DIMENSION 10000"});
  ExpectBadInput(PlanTsp(kThreeNodes + "4 1 1\nEOF\n", temp),
                 {temp / "x.tsp:9: NODE_COORD_SECTION holds more than DIMENSION's 3 nodes"});
  EXPECT_FALSE(fs::exists(temp.path() / "x.tour"));
}

// Case 4: weights whose sum overflows once printed "2 nodes, tour length inf".
TEST(BadInput, TsplibWeightsThatOverflowATourAreRefused) {
  TempDir temp;
  ExpectBadInput(PlanTsp("NAME: x\nTYPE: TSP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                         "EDGE_WEIGHT_FORMAT: UPPER_ROW\nEDGE_WEIGHT_SECTION\n"
                         "1e308 1e308 1e308\n1e308 1e308\n1e308\nEOF\n",
                         temp),
                 {temp / "x.tsp:7: 1e308 is beyond +-1e+12"});
  EXPECT_FALSE(fs::exists(temp.path() / "x.tour"));
}

// Case 3, the time limit: 5,000 EUC_2D nodes end at --time-limit with a whole tour.
TEST(BadInput, TspOfFiveThousandNodesStopsAtTheTimeLimit) {
  TempDir temp;
  std::ostringstream tsp;
  tsp << "NAME: big\nTYPE: TSP\nDIMENSION: 5000\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n";
  std::uint64_t state = 12345;
  for (int i = 1; i <= 5000; ++i) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    tsp << i << " " << (state >> 44) % 100000 << " " << (state >> 20) % 100000 << "\n";
  }
  tsp << "EOF\n";
  const Result r = PlanTsp(tsp.str(), temp, "--json --time-limit 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["nodes"], 5000);
  EXPECT_EQ(json["time_limit_reached"], true);
  const std::vector<int> tour = json["tour"];
  EXPECT_EQ(std::set<int>(tour.begin(), tour.end()).size(), 5000u);
  EXPECT_NE(io::testing::ReadFile(temp / "x.tour").find("DIMENSION : 5000"), std::string::npos);
}

// Case 11: the TSPLIB library's own files, as Debian's glpk-utils ships them
// (DISPLAY_DATA_TYPE, DISPLAY_DATA_SECTION), to their published optima's
// neighbourhood (dantzig42: 699, gr120: 6942).
TEST(BadInput, TsplibLibraryFilesAreRead) {
  TempDir temp;
  for (const auto& [name, optimum] : {std::pair<std::string, double>{"dantzig42", 699},
                                      std::pair<std::string, double>{"gr120", 6942}}) {
    const Result r =
        Flue("plan tsp --json " + std::string(FLUE_TSP_DATA) + "/" + name + ".tsp", temp);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json json = nlohmann::json::parse(r.out);
    EXPECT_EQ(json["name"], name);
    EXPECT_GE(json["length"].get<double>(), optimum);
    EXPECT_LE(json["length"].get<double>(), optimum * 1.02) << name;
  }
}

// Case 12: a mistyped command is an error with the nearest name, not the help.
TEST(BadInput, UnknownCommandSuggestsTheNearest) {
  TempDir temp;
  ExpectBadInput(Flue("chek --help", temp), {"unknown command 'chek' (did you mean 'check'?)"});
  ExpectBadInput(Flue("plan tspp --help", temp),
                 {"unknown command 'tspp' (did you mean 'tsp'?)", "`flue plan --help`"});
  const Result far = Flue("fly-to-the-moon", temp);
  ExpectBadInput(far, {"unknown command 'fly-to-the-moon'"});
  EXPECT_EQ(far.err.find("did you mean"), std::string::npos) << far.err;
  EXPECT_EQ(Flue("plan tsp --help", temp).exit_code, 0);
}

void WriteDefects(const std::string& path, const std::string& defects) {
  io::testing::WriteFile(path, "{\"frame\": \"chimney\", \"defects\": [" + defects + "]}");
}

// Case 9: ids that are not ints, ids given twice, more defects than one plan
// takes (20,000 once took 3.2 GB and died of bad_alloc).
TEST(BadInput, DefectsFileIdsAndCountAreChecked) {
  TempDir temp;
  const std::string d = temp / "d.json";
  const std::string at = ", \"position_m\": [2.2, 0, 3]}";
  const std::string reinspect = "plan reinspect " + d + " --out " + (temp / "out");
  WriteDefects(d, "{\"id\": 1" + at + ", {\"id\": 2147483648" + at);
  ExpectBadInput(Flue(reinspect, temp), {d + ": defects[1]: id 2147483648 is not an id"});
  WriteDefects(d, "{\"id\": 1e20" + at);
  ExpectBadInput(Flue(reinspect, temp), {d + ": defects[0]: id 1e+20 is not an id"});
  WriteDefects(d, "{\"id\": 7" + at + ", {\"id\": 7" + at);
  ExpectBadInput(Flue(reinspect, temp),
                 {d + ": defects[1] has id 7, as defects[0] has; ids must be unique"});
  WriteDefects(d, "{\"id\": 7, \"position_m\": [2.2, 0, 1e300]}");
  ExpectBadInput(Flue(reinspect, temp), {d + ": defects[0]: a position beyond"});
  WriteDefects(d, "");
  ExpectBadInput(Flue(reinspect, temp), {d + ": no defects to reinspect"});
  std::string many;
  for (int i = 0; i < 20000; ++i)
    many += (i > 0 ? ", {\"id\": " : "{\"id\": ") + std::to_string(i) + at;
  WriteDefects(d, many);
  ExpectBadInput(Flue(reinspect, temp),
                 {d + ": 20000 defects to reinspect; one plan takes at most 2000"});
  EXPECT_FALSE(fs::exists(temp.path() / "out"));
}

// Case 6: images whose header already failed are not decoded (a header of
// 100000 x 100000 once ended the check with OpenCV's "internal error"); a
// symlink loop or a 5 MB file name are the frame's problem, the report kept.
TEST(BadInput, CheckDecodeReportsBadImagesByFrame) {
  TempDir temp;
  io::testing::CopyTinyFlight(temp.path() / "f");
  const fs::path frame = temp.path() / "f/mav0/cam1/data/1700000000300000000.png";
  std::string png = io::testing::ReadFile(frame.string());
  ASSERT_GT(png.size(), 24u);
  for (int k = 0; k < 2; ++k) {  // IHDR width and height, big-endian, at bytes 16 and 20
    const std::uint32_t v = 100000;
    for (int b = 0; b < 4; ++b) png[16 + 4 * k + b] = static_cast<char>(v >> (24 - 8 * b));
  }
  io::testing::WriteFile(frame.string(), png);
  const std::string where = "mav0/cam1/data/1700000000300000000.png (data.csv:5)";
  Result r = Flue("check --decode " + (temp / "f"), temp);
  ExpectBadInput(r, {});
  EXPECT_NE(r.out.find(where + ": image is 100000x100000 but the calibration"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("1 error(s)"), std::string::npos) << r.out;

  fs::remove(frame);
  fs::create_symlink(frame, frame);  // a loop
  r = Flue("check --decode " + (temp / "f"), temp);
  ExpectBadInput(r, {});
  EXPECT_NE(r.out.find(where + ": missing or unreadable"), std::string::npos) << r.out;

  fs::remove(frame);
  io::testing::ReplaceInFile(temp / "f/mav0/cam1/data.csv", "1700000000300000000.png",
                             std::string(5'000'000, 'x') + ".png");
  r = Flue("check --decode " + (temp / "f"), temp);
  ExpectBadInput(r, {});
  EXPECT_NE(r.out.find("mav0/cam1/data.csv:5: filename of 5000004 characters; a file name has at "
                       "most 255"),
            std::string::npos)
      << r.out.substr(0, 2000);
}

// Replaces the first number after `key` in `path` by `value`.
void SetFirstNumberAfter(const std::string& path, const std::string& key,
                         const std::string& value) {
  std::string text = io::testing::ReadFile(path);
  const std::size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos) << key;
  const std::size_t start = text.find_first_of("-0123456789", at + key.size());
  const std::size_t end = text.find_first_of(", ]\n", start);
  text.replace(start, end - start, value);
  io::testing::WriteFile(path, text);
}

// Case 10: a distortion coefficient of 1e300 or a position of 1e300 m is no
// calibration and no pose.
TEST(BadInput, CheckRefusesImplausibleCalibrationAndPoses) {
  TempDir temp;
  io::testing::CopyTinyFlight(temp.path() / "f");
  SetFirstNumberAfter(temp / "f/camchain.yaml", "distortion_coeffs", "1e300");
  Result r = Flue("check " + (temp / "f"), temp);
  ExpectBadInput(r, {});
  EXPECT_NE(r.out.find("camchain.yaml"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("distortion coefficient 1 is 1e+300, beyond +-100"), std::string::npos)
      << r.out;

  io::testing::CopyTinyFlight(temp.path() / "g");
  std::string poses = io::testing::ReadFile(temp / "g/poses.csv");
  const std::size_t row = poses.find('\n') + 1, comma = poses.find(',', row) + 1;
  poses.replace(comma, poses.find(',', comma) - comma, "1e300");
  io::testing::WriteFile(temp / "g/poses.csv", poses);
  r = Flue("check --strict " + (temp / "g"), temp);
  ExpectBadInput(r, {});
  EXPECT_NE(r.out.find("poses.csv:2: position 1e+300 m is beyond +-1e+08 m"), std::string::npos)
      << r.out;
}

// Case 11: a TUM file whose comment holds a comma is TUM, not EuRoC CSV.
TEST(BadInput, TumWithACommaInItsCommentIsRead) {
  TempDir temp;
  io::testing::CopyTinyFlight(temp.path() / "f");
  std::string tum = io::testing::ReadFile(temp / "f/poses.tum");
  ASSERT_EQ(tum.rfind("# timestamp tx ty tz qx qy qz qw\n", 0), 0u) << tum.substr(0, 80);
  tum.insert(tum.find('\n'), "  (world_from_body, onboard estimate)");
  io::testing::WriteFile(temp / "traj.txt", tum);
  const Result r = Flue("check --poses " + (temp / "traj.txt") + " " + (temp / "f"), temp);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.out.find("expected 8 fields"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("traj.txt: "), std::string::npos) << r.out;
}

// Case 7: read-only commands never write, and an SQLite file that is not a
// flue project is refused, unchanged.
TEST(BadInput, ForeignSqliteIsRefusedAndReadOnlyCommandsWriteNothing) {
  TempDir temp;
  fs::create_directories(temp.path() / "in");
  const std::string foreign = temp / "in/foreign.db";
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(foreign.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE birds (name TEXT); INSERT INTO birds VALUES ('swift')",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string before = io::testing::ReadFile(foreign);
  for (const std::string& command :
       {"defects list " + foreign, "defects export " + foreign + " --out " + (temp / "d.json"),
        "plan reinspect " + foreign + " --out " + (temp / "out"), "jobs " + foreign,
        "defects add " + foreign + " --u 1 --v 1", "project " + foreign}) {
    ExpectBadInput(Flue(command, temp),
                   {foreign + ": not a flue project database (its tables are birds"});
    EXPECT_EQ(io::testing::ReadFile(foreign), before) << command;
  }
  EXPECT_FALSE(fs::exists(temp.path() / "out"));
  EXPECT_FALSE(fs::exists(temp.path() / "d.json"));

  // A flue project, listed and planned from: its file is not changed.
  const std::string project = temp / "in/p.db";
  ASSERT_EQ(Flue("project " + project, temp).exit_code, 0);
  ASSERT_EQ(Flue("defects add " + project + " --u 1 --v 2", temp).exit_code, 0);
  const std::string kept = io::testing::ReadFile(project);
  ASSERT_FALSE(kept.empty());
  EXPECT_EQ(Flue("defects list " + project, temp).exit_code, 0);
  EXPECT_EQ(Flue("jobs " + project, temp).exit_code, 0);
  ExpectBadInput(Flue("plan reinspect " + project + " --out " + (temp / "out"), temp),
                 {project + ": the project names no wall"});
  EXPECT_EQ(io::testing::ReadFile(project), kept);
  EXPECT_FALSE(fs::exists(temp.path() / "out"));
}

}  // namespace
}  // namespace flue::app
