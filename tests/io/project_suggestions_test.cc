#include <gtest/gtest.h>

#include "io/error.h"
#include "io/project_db.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

SuggestionRecord Candidate(const std::string& category, double u, double v, double score) {
  SuggestionRecord r;
  r.category = category;
  r.score = score;
  r.depth_mm = 25;
  r.sigmas = 30;
  r.area_m2 = 0.02;
  r.u_min_m = u - 0.1;
  r.u_max_m = u + 0.1;
  r.v_min_m = v - 0.04;
  r.v_max_m = v + 0.04;
  r.shape_uv = {{u - 0.1, v - 0.04}, {u + 0.1, v - 0.04}, {u + 0.1, v + 0.04}};
  return r;
}

TEST(ProjectSuggestions, AcceptMakesADefectRejectIsRememberedAndReadingNeverWrites) {
  testing::TempDir dir;
  const std::string path = dir / "project.db";
  {
    ProjectDatabase db(path);
    EXPECT_TRUE(db.Suggestions().empty());  // no table yet, none made by reading
  }
  ProjectDatabase db(path);
  const std::int64_t a = db.AddSuggestion(Candidate("missing_brick", 1, 2, 50));
  const std::int64_t b = db.AddSuggestion(Candidate("displaced", 3, 2, 80));
  const std::int64_t c = db.AddSuggestion(Candidate("crack", 5, 2, 10));
  std::vector<SuggestionRecord> all = db.Suggestions();
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].id, b);  // by score
  EXPECT_EQ(all[2].shape_uv.size(), 3u);

  const std::int64_t defect = db.AcceptSuggestion(a, 4);
  const DefectRecord d = db.Defect(defect);
  EXPECT_EQ(d.category, "missing_brick");
  EXPECT_EQ(d.severity, 4);
  EXPECT_NEAR(d.u_m, 1, 1e-9);
  EXPECT_NEAR(d.width_m, 0.2, 1e-9);
  EXPECT_NE(d.note.find("25.0 mm deep"), std::string::npos) << d.note;
  EXPECT_EQ(db.Defect(db.AcceptSuggestion(b)).category, "other");  // no "displaced" category
  db.RejectSuggestion(c);
  EXPECT_THROW(db.RejectSuggestion(c), InputError);  // decided already
  EXPECT_THROW(db.AcceptSuggestion(a), InputError);
  EXPECT_THROW(db.AcceptSuggestion(99), InputError);

  db.AddSuggestion(Candidate("spalling", 7, 2, 5));
  EXPECT_EQ(db.RemoveOpenSuggestions(), 1u);  // a re-run replaces the open ones only
  EXPECT_EQ(db.Suggestions("rejected").size(), 1u);
  EXPECT_EQ(db.Suggestions("accepted").size(), 2u);
  EXPECT_EQ(db.Defects().size(), 2u);
  EXPECT_TRUE(db.Suggestion(c).Overlaps(4.95, 5.05, 1.99, 2.01, 0));
  EXPECT_FALSE(db.Suggestion(c).Overlaps(5.2, 5.3, 2.2, 2.3, 0.01));
}

TEST(ProjectSuggestions, AcceptWithoutASeverityTakesTheGuessAndReopenUndoesADecision) {
  testing::TempDir dir;
  ProjectDatabase db(dir / "project.db");
  SuggestionRecord crack = Candidate("crack", 1, 2, 9);
  crack.length_m = 0.2;
  crack.depth_mm = 3;
  EXPECT_EQ(crack.GuessedSeverity(), 2);
  crack.length_m = 1.4;
  EXPECT_EQ(crack.GuessedSeverity(), 4);
  crack.depth_mm = -12;  // proud or deep, the size counts
  EXPECT_EQ(crack.GuessedSeverity(), 5);
  SuggestionRecord bricks = Candidate("missing_brick", 3, 2, 8);
  EXPECT_EQ(bricks.GuessedSeverity(), 4);
  bricks.area_m2 = 0.3;
  EXPECT_EQ(bricks.GuessedSeverity(), 5);
  SuggestionRecord spall = Candidate("spalling", 5, 2, 7);
  spall.depth_mm = 8;
  EXPECT_EQ(spall.GuessedSeverity(), 3);
  EXPECT_EQ(Candidate("displaced", 0, 0, 1).GuessedSeverity(), 3);

  const std::int64_t c = db.AddSuggestion(crack), b = db.AddSuggestion(bricks);
  const std::int64_t defect = db.AcceptSuggestion(c);
  EXPECT_EQ(db.Defect(defect).severity, 5);
  db.RejectSuggestion(b);
  EXPECT_THROW(db.ReopenSuggestion(99), InputError);
  db.ReopenSuggestion(c);  // the defect it made goes, as a removal
  EXPECT_TRUE(db.Defects().empty());
  EXPECT_EQ(db.Defects(true).size(), 1u);
  EXPECT_EQ(db.Suggestion(c).status, "open");
  EXPECT_EQ(db.Suggestion(c).defect_id, 0);
  EXPECT_THROW(db.ReopenSuggestion(c), InputError);  // open already
  db.ReopenSuggestion(b);
  EXPECT_EQ(db.Suggestions("open").size(), 2u);
  EXPECT_NE(db.AcceptSuggestion(c), defect);  // accepted again: a new defect
}

}  // namespace
}  // namespace flue::io
