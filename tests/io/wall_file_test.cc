#include "io/wall_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/defects_file.h"
#include "io/error.h"
#include "io/json_file.h"
#include "io/mesh_file.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

using testing::TempDir;

TEST(WallFile, ReadsWallJsonAndRefusesOtherFiles) {
  TempDir dir;
  nlohmann::json j = {
      {"format", "flue unwrapped wall 1"},
      {"axis",
       {{"base_m", {0, 0, 0}},
        {"direction", {0, 0, 1}},
        {"radius_m", 1.8},
        {"taper", 0},
        {"height_m", 4.4}}},
      {"mm_per_px", 2.0},
      {"width_px", 5655},
      {"height_px", 2200},
      {"u_min_m", 0.0},
      {"v_min_m", 0.0},
      {"v_max_m", 4.4},
      {"deviation", {{"false_colour_range_mm", 8.0}}},
      {"layers", {{"colour_dzi", "colour.dzi"}, {"deviation_dzi", "deviation.dzi"}}}};
  std::ofstream(dir / "wall.json") << j.dump();
  const WallImageGrid g = ReadWallFile(dir.path().string());
  EXPECT_EQ(g.width_px, 5655);
  EXPECT_DOUBLE_EQ(g.deviation_range_mm, 8.0);
  EXPECT_EQ(std::filesystem::path(g.colour_dzi).filename(), "colour.dzi");
  EXPECT_EQ(std::filesystem::path(g.colour_dzi).parent_path(), dir.path());
  EXPECT_DOUBLE_EQ(g.UvAt({0, 0}).y(), 4.4);  // the top row is the highest

  j.erase("mm_per_px");
  std::ofstream(dir / "wall.json") << j.dump();
  try {
    ReadWallFile(dir / "wall.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("wall.json: not a flue wall.json"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ReadWallFile(dir / "nothing"), InputError);
}

// What WriteWallFile writes, ReadWallFile reads back, and the job's sections
// stay as they were given.
TEST(WallFile, WrittenGridReadsBack) {
  TempDir dir;
  WallImageGrid g;
  g.axis.base = {0.3, -0.2, 0.1};
  g.axis.axis = Eigen::Vector3d(0.05, -0.03, 1).normalized();
  g.axis.radius_m = 2.75;
  g.axis.taper = -0.0056;
  g.axis.height_m = 12;
  g.mm_per_px = 4;
  g.width_px = 4320;
  g.height_px = 3000;
  g.u_min_m = 0.01;
  g.v_min_m = -0.5;
  g.v_max_m = 11.5;
  g.deviation_range_mm = 7;
  const nlohmann::json layers = {{"colour", "colour.tif"}, {"colour_dzi", "colour.dzi"}};
  const nlohmann::json sections = {{"mesh", {{"faces", 12}}},
                                   {"deviation", {{"smoothing_m", 0.2}}}};
  WriteWallFile(dir / "wall.json", g, layers, sections);
  const WallImageGrid back = ReadWallFile(dir.path().string());
  EXPECT_EQ(back.width_px, g.width_px);
  EXPECT_EQ(back.height_px, g.height_px);
  EXPECT_DOUBLE_EQ(back.mm_per_px, g.mm_per_px);
  EXPECT_DOUBLE_EQ(back.u_min_m, g.u_min_m);
  EXPECT_DOUBLE_EQ(back.v_min_m, g.v_min_m);
  EXPECT_DOUBLE_EQ(back.v_max_m, g.v_max_m);
  EXPECT_DOUBLE_EQ(back.deviation_range_mm, 7);
  EXPECT_LT((back.axis.base - g.axis.base).norm(), 1e-12);
  EXPECT_LT((back.axis.axis - g.axis.axis).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(back.axis.taper, g.axis.taper);
  EXPECT_EQ(std::filesystem::path(back.colour_dzi).filename(), "colour.dzi");
  EXPECT_TRUE(back.deviation_dzi.empty());
  const Eigen::Vector2d uv(1.234, 5.678);
  EXPECT_LT((back.WorldPoint(uv) - g.WorldPoint(uv)).norm(), 1e-9);
  const nlohmann::json j = ReadJsonFile(dir / "wall.json");
  EXPECT_EQ(j.at("mesh").at("faces"), 12);
  EXPECT_EQ(j.at("deviation").at("smoothing_m"), 0.2);
  EXPECT_EQ(j.at("deviation").at("false_colour_range_mm"), 7.0);
  EXPECT_EQ(j.at("format"), "flue unwrapped wall 1");
  EXPECT_LT((ReadWallAxis(dir / "wall.json").axis - g.axis.axis).norm(), 1e-12);
}

TEST(DefectsFile, RoundTripKeepsEveryField) {
  TempDir dir;
  DefectsFile f;
  f.frame = "chimney frame";
  f.defects.reserve(2);  // a and b stay where they are
  DefectEntry& a = f.defects.emplace_back();
  a.id = 3;
  a.position_m = {1.5, -2.0, 7.25};
  a.fields = {{"type", "crack"}, {"depth_mm", 6.0}, {"polyline_uv_m", {{0.1, 0.2}, {0.3, 0.4}}}};
  DefectEntry& b = f.defects.emplace_back();
  b.id = 12;
  b.position_m = {0, 2.75, 1};
  b.inspection_pose = InspectionPose{{0, 1.25, 1}, M_PI / 2};
  WriteDefectsFile(dir / "defects.json", f);
  const DefectsFile back = ReadDefectsFile(dir / "defects.json");
  EXPECT_EQ(back.frame, "chimney frame");
  ASSERT_EQ(back.defects.size(), 2u);
  EXPECT_EQ(back.defects[0].id, 3);
  EXPECT_EQ(back.defects[0].position_m, a.position_m);
  EXPECT_FALSE(back.defects[0].inspection_pose);
  EXPECT_EQ(back.defects[0].fields, a.fields);
  ASSERT_TRUE(back.defects[1].inspection_pose);
  EXPECT_EQ(back.defects[1].inspection_pose->position_m, b.inspection_pose->position_m);
  EXPECT_DOUBLE_EQ(back.defects[1].inspection_pose->yaw_rad, M_PI / 2);
  // Not a defects.json: the file and what is expected are named.
  std::ofstream(dir / "bad.json") << R"({"defects": [{"id": 1}]})";
  try {
    ReadDefectsFile(dir / "bad.json");
    FAIL();
  } catch (const InputError& e) {
    // ... and the entry at fault.
    EXPECT_NE(std::string(e.what()).find("bad.json: defects[0]: expected {\"id\", \"position_m\""),
              std::string::npos)
        << e.what();
  }
}

TEST(MeshFile, TheFormatComesFromTheContentThenTheName) {
  TempDir dir;
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2}};
  WritePly(dir / "wall.bin", m);  // a PLY whatever its name
  EXPECT_EQ(MeshFileFormat(dir / "wall.bin"), MeshFormat::kPly);
  EXPECT_EQ(ReadMeshFile(dir / "wall.bin").faces.size(), 1u);
  std::ofstream(dir / "tri.OBJ") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_EQ(MeshFileFormat(dir / "tri.OBJ"), MeshFormat::kObj);
  EXPECT_EQ(OpenMeshFile(dir / "tri.OBJ")->counts().faces, 1u);
  EXPECT_EQ(OpenMeshFile(dir / "wall.bin")->counts().vertices, 3u);
  std::ofstream(dir / "notes.txt") << "solid nothing\n";
  EXPECT_THROW(MeshFileFormat(dir / "notes.txt"), InputError);
  EXPECT_THROW(MeshFileFormat(dir / "missing.ply"), InputError);
}

}  // namespace
}  // namespace flue::io
