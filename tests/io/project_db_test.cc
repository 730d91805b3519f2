#include "io/project_db.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "io/error.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

using testing::TempDir;

DefectRecord Crack(double u, double v) {
  DefectRecord d;
  d.u_m = u;
  d.v_m = v;
  d.category = "crack";
  d.severity = 4;
  d.note = "hairline, 40 cm";
  return d;
}

TEST(ProjectDatabase, DefectsSurviveReopeningAndRemovalIsUndoable) {
  TempDir dir;
  const std::string path = dir / "project.db";
  std::int64_t a = 0, b = 0;
  {
    ProjectDatabase db(path);
    a = db.AddDefect(Crack(1.5, 2.25));
    DefectRecord box = Crack(3, 4);
    box.category = "missing_brick";
    box.width_m = 0.25;
    box.height_m = 0.12;
    box.image = "cam0/data/123.png";
    box.view_pose = std::array<double, 4>{0.5, -1.0, 3.0, 1.25};
    b = db.AddDefect(box);
  }  // closed without anything else: every change was committed when made
  ProjectDatabase db(path);
  std::vector<DefectRecord> d = db.Defects();
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].id, a);
  EXPECT_DOUBLE_EQ(d[0].u_m, 1.5);
  EXPECT_DOUBLE_EQ(d[0].v_m, 2.25);
  EXPECT_FALSE(d[0].IsBox());
  EXPECT_EQ(d[0].note, "hairline, 40 cm");
  EXPECT_GT(d[0].created_unix_s, 1.7e9);
  EXPECT_TRUE(d[1].IsBox());
  EXPECT_EQ(d[1].category, "missing_brick");
  EXPECT_EQ(d[1].image, "cam0/data/123.png");
  ASSERT_TRUE(d[1].view_pose);
  EXPECT_EQ((*d[1].view_pose)[3], 1.25);
  EXPECT_FALSE(d[0].view_pose);

  db.RemoveDefect(a);
  ASSERT_EQ(db.Defects().size(), 1u);
  EXPECT_EQ(db.Defects()[0].id, b);
  ASSERT_EQ(db.Defects(true).size(), 2u);
  EXPECT_TRUE(db.Defects(true)[0].removed);
  db.RestoreDefect(a);  // undo: the same id comes back
  EXPECT_EQ(db.Defects()[0].id, a);

  DefectRecord changed = db.Defect(b);
  changed.severity = 5;
  changed.note = "two bricks";
  db.UpdateDefect(changed);
  EXPECT_EQ(db.Defect(b).severity, 5);
  EXPECT_EQ(db.Defect(b).note, "two bricks");
}

TEST(ProjectDatabase, InvalidDefectsAndUnknownIdsAreRefused) {
  TempDir dir;
  ProjectDatabase db(dir / "project.db");
  DefectRecord d = Crack(0, 0);
  d.category = "scratch";
  try {
    db.AddDefect(d);
    FAIL() << "unknown category accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown defect category 'scratch'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("missing_brick"), std::string::npos);  // lists them
  }
  d = Crack(0, 0);
  d.severity = 6;
  EXPECT_THROW(db.AddDefect(d), InputError);
  d = Crack(0, 0);
  d.width_m = 0.1;  // a box needs both sides
  EXPECT_THROW(db.AddDefect(d), InputError);
  d = Crack(std::nan(""), 0);
  EXPECT_THROW(db.AddDefect(d), InputError);
  EXPECT_TRUE(db.Defects().empty());
  EXPECT_THROW(db.RemoveDefect(42), InputError);
  EXPECT_THROW(db.Defect(42), InputError);
}

TEST(ProjectDatabase, InputsAreStoredRelativeToTheProjectAndMoveWithIt) {
  TempDir dir;
  std::filesystem::create_directories(dir / "a/wall");
  {
    ProjectDatabase db(dir / "a/project.db");
    db.SetInput("wall", dir / "a/wall");
    db.SetInput("flight", "/data/flights/2026-12-01");  // elsewhere: stays absolute
    db.SetInput("wall", dir / "a/wall/");               // replaces
  }
  std::filesystem::rename(dir / "a", dir / "b");
  const ProjectDatabase db(dir / "b/project.db");
  const auto inputs = db.Inputs();
  ASSERT_EQ(inputs.size(), 2u);
  EXPECT_TRUE(std::filesystem::equivalent(inputs.at("wall"), dir / "b/wall"));
  EXPECT_EQ(inputs.at("flight").substr(0, 6), "/data/");
}

TEST(ProjectDatabase, AFileThatIsNotADatabaseIsNamed) {
  TempDir dir;
  std::ofstream(dir / "notes.db") << "these are my notes, not a database\n";
  try {
    ProjectDatabase db(dir / "notes.db");
    FAIL() << "opened a text file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("notes.db: not a flue project database"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace flue::io
