// flue-review's --script language without GL: the command table, each
// command's arguments, and the errors a script's author reads.

#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "app/review/script.h"
#include "io/error.h"
#include "tests/support/flight_fixture.h"

namespace flue::review {
namespace {

// The message ParseScriptLine throws for `line` ("" when it parses).
std::string ErrorOf(const std::string& line) {
  try {
    ParseScriptLine(line);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

ScriptCommand Parsed(const std::string& line) {
  const std::optional<ScriptCommand> c = ParseScriptLine(line);
  if (!c) throw std::logic_error("no command in '" + line + "'");
  return *c;
}

// A valid word for each argument type, and the variant index it parses to.
std::string SampleOf(const ScriptArgSpec& a) {
  switch (a.type) {
    case ScriptArgType::kInt:
      return "3";
    case ScriptArgType::kIndex:
      return "2";
    case ScriptArgType::kId:
      return "17";
    case ScriptArgType::kDouble:
      return "-1.5";
    case ScriptArgType::kFloat:
      return "0.25";
    case ScriptArgType::kWord:
      return a.choices.empty() ? "word" : a.choices.back();
    case ScriptArgType::kRest:
      return "a few words";
  }
  return "";
}

std::size_t VariantIndexOf(ScriptArgType type) {
  switch (type) {
    case ScriptArgType::kInt:
      return ScriptValue(int{}).index();
    case ScriptArgType::kIndex:
      return ScriptValue(std::size_t{}).index();
    case ScriptArgType::kId:
      return ScriptValue(std::int64_t{}).index();
    case ScriptArgType::kDouble:
      return ScriptValue(double{}).index();
    case ScriptArgType::kFloat:
      return ScriptValue(float{}).index();
    case ScriptArgType::kWord:
    case ScriptArgType::kRest:
      return ScriptValue(std::string{}).index();
  }
  return 0;
}

TEST(ReviewScript, EveryCommandInTheTableParsesItsArgumentsAndNamesAMissingOne) {
  std::set<std::string> names;
  std::set<ScriptVerb> verbs;
  for (const ScriptCommandSpec& spec : ScriptCommands()) {
    EXPECT_TRUE(names.insert(spec.name).second) << "twice: " << spec.name;
    EXPECT_TRUE(verbs.insert(spec.verb).second) << "verb twice: " << spec.name;
    std::string line = spec.name, short_line;
    for (const ScriptArgSpec& a : spec.args) {
      short_line = line;
      line.append(" ").append(SampleOf(a));
    }
    const ScriptCommand c = Parsed(line);
    EXPECT_EQ(c.verb, spec.verb) << line;
    ASSERT_EQ(c.args.size(), spec.args.size()) << line;
    for (std::size_t i = 0; i < spec.args.size(); ++i)
      EXPECT_EQ(c.args[i].index(), VariantIndexOf(spec.args[i].type)) << line << " arg " << i;
    // Without its last argument (a rest of line may be empty).
    if (!spec.args.empty() && spec.args.back().type != ScriptArgType::kRest) {
      EXPECT_EQ(ErrorOf(short_line), "expected " + spec.args.back().expected) << short_line;
    }
  }
  EXPECT_EQ(names.size(), 31u);  // the 31 ScriptVerbs, each with its line in the table
}

TEST(ReviewScript, ArgumentsHaveTheirTypesAndValues) {
  const ScriptCommand view = Parsed("view 3.0 2.0 2");
  EXPECT_EQ(view.verb, ScriptVerb::kView);
  EXPECT_EQ(view.Arg<double>(0), 3.0);
  EXPECT_EQ(view.Arg<double>(1), 2.0);
  EXPECT_EQ(view.Arg<double>(2), 2.0);
  const ScriptCommand bench = Parsed("  bench-pan\t400 -12 0  ");
  EXPECT_EQ(bench.verb, ScriptVerb::kBenchPan);
  EXPECT_EQ(bench.Arg<int>(0), 400);
  EXPECT_EQ(bench.Arg<double>(1), -12.0);
  EXPECT_EQ(bench.Arg<double>(2), 0.0);
  EXPECT_EQ(Parsed("layer deviation 0.3").Arg<std::string>(0), "deviation");
  EXPECT_EQ(Parsed("layer deviation 0.3").Arg<float>(1), 0.3f);
  EXPECT_EQ(Parsed("choose-image 4").Arg<std::size_t>(0), 4u);
  EXPECT_EQ(Parsed("select 12345678901").Arg<std::int64_t>(0), 12345678901);
  EXPECT_EQ(Parsed("drag 600 350 700 450").Arg<double>(3), 450.0);
  EXPECT_EQ(Parsed("screenshot /tmp/a b.png").Arg<std::string>(0), "/tmp/a");
  EXPECT_EQ(Parsed("upload udp:127.0.0.1:14550").Arg<std::string>(0), "udp:127.0.0.1:14550");
  EXPECT_EQ(Parsed("mode box").Arg<std::string>(0), "box");
  // on|off switches keep the word: anything but "on" is off to the app.
  EXPECT_EQ(Parsed("grid maybe").Arg<std::string>(0), "maybe");
  // Words after the last argument are ignored.
  EXPECT_EQ(Parsed("fit now please").verb, ScriptVerb::kFit);
  EXPECT_TRUE(Parsed("quit 1").args.empty());
}

TEST(ReviewScript, ANoteIsTheRestOfTheLine) {
  EXPECT_EQ(Parsed("note seen in  the script ").Arg<std::string>(0), "seen in  the script ");
  EXPECT_EQ(Parsed("note").Arg<std::string>(0), "");
  EXPECT_EQ(Parsed("note   # not a comment").Arg<std::string>(0), "# not a comment");
}

TEST(ReviewScript, NumbersAreReadAsStreamsReadThem) {
  // An int stops at the point and leaves the rest for the next argument, as
  // scripts have always been read.
  const ScriptCommand c = Parsed("bench-pan 400.5 -12 0");
  EXPECT_EQ(c.Arg<int>(0), 400);
  EXPECT_EQ(c.Arg<double>(1), 0.5);
  EXPECT_EQ(c.Arg<double>(2), -12.0);
  EXPECT_EQ(Parsed("zoom 1e-1").Arg<double>(0), 0.1);
}

TEST(ReviewScript, BlankLinesAndCommentsAreNoCommand) {
  EXPECT_FALSE(ParseScriptLine(""));
  EXPECT_FALSE(ParseScriptLine("   \t "));
  EXPECT_FALSE(ParseScriptLine("# view 1 2 3"));
  EXPECT_FALSE(ParseScriptLine("  #wiggle"));
}

TEST(ReviewScript, BadLinesSayWhatWasExpected) {
  EXPECT_EQ(ErrorOf("wiggle 3"), "unknown command 'wiggle'");
  EXPECT_EQ(ErrorOf("Fit"), "unknown command 'Fit'");
  EXPECT_EQ(ErrorOf("frames"), "expected a frame count");
  EXPECT_EQ(ErrorOf("frames many"), "expected a frame count");
  EXPECT_EQ(ErrorOf("view 3.0 2.0"), "expected mm per screen pixel");
  EXPECT_EQ(ErrorOf("view x 2.0 2"), "expected u in metres");
  EXPECT_EQ(ErrorOf("drag 1 2 3"), "expected y1");
  EXPECT_EQ(ErrorOf("select one"), "expected a defect id");
  EXPECT_EQ(ErrorOf("layer colour"), "expected an opacity 0..1");
  EXPECT_EQ(ErrorOf("layer hue 0.5"), "layer 'hue': expected colour or deviation");
  EXPECT_EQ(ErrorOf("mode lasso"), "mode 'lasso': expected pan, point or box");
  EXPECT_EQ(ErrorOf("mode"), "expected pan, point or box");
  EXPECT_EQ(ErrorOf("screenshot"), "expected a PNG path");
  EXPECT_EQ(ErrorOf("upload"), "expected udp:HOST:PORT");
  EXPECT_EQ(ErrorOf("bench-pan 10 -12"), "expected dy");
  EXPECT_EQ(ErrorOf("orbit 30 20"), "expected distance in metres");
}

// Issue 28, case 8: a negative frame count waited for ever, a huge one for
// days; the script names the line with the range.
TEST(ReviewScript, FrameCountsOutOfRangeAreRefused) {
  EXPECT_EQ(ErrorOf("frames -1"), "frames '-1': expected a frame count in 0..100000");
  EXPECT_EQ(ErrorOf("frames 999999999"), "frames '999999999': expected a frame count in 0..100000");
  EXPECT_EQ(ErrorOf("bench-pan -5 1 1"), "bench-pan '-5': expected a frame count in 1..100000");
  EXPECT_EQ(ErrorOf("bench-pan 0 1 1"), "bench-pan '0': expected a frame count in 1..100000");
  EXPECT_EQ(Parsed("frames 0").Arg<int>(0), 0);
  EXPECT_EQ(Parsed("bench-pan 100000 1 1").Arg<int>(0), 100000);
  std::istringstream text("fit\nframes -1\n");
  ScriptReader script("session.txt", text);
  script.Next();
  try {
    script.Next();
    ADD_FAILURE() << "frames -1 parsed";
  } catch (const ScriptError& e) {
    EXPECT_EQ(std::string(e.what()),
              "session.txt:2: frames '-1': expected a frame count in 0..100000");
  }
}

TEST(ReviewScript, UsageListsEveryCommandWithItsArguments) {
  const std::string usage = ScriptUsage();
  EXPECT_EQ(
      usage.rfind("fit, view U V MM_PER_PX, pan DX DY, zoom F, layer colour|deviation OPACITY", 0),
      0u)
      << usage;
  EXPECT_NE(usage.find(", note TEXT, "), std::string::npos) << usage;
  EXPECT_NE(usage.find(", bench-pan FRAMES DX DY, quit"), std::string::npos) << usage;
  for (const ScriptCommandSpec& spec : ScriptCommands()) {
    const bool first = &spec == &ScriptCommands().front();
    EXPECT_NE(usage.find((first ? "" : ", ") + spec.name), std::string::npos) << spec.name;
  }
  std::size_t commas = 0;
  for (std::size_t at = 0; (at = usage.find(", ", at)) != std::string::npos; ++at) ++commas;
  EXPECT_EQ(commas + 1, ScriptCommands().size());
}

TEST(ReviewScript, TheReaderPlacesItsErrorsByFileAndLine) {
  std::istringstream text("fit\n\n# the next line is wrong\nwiggle 3\nquit\n");
  ScriptReader script("session.txt", text);
  EXPECT_FALSE(script.done());
  const std::optional<ScriptCommand> fit = script.Next();
  ASSERT_TRUE(fit);
  EXPECT_EQ(fit->verb, ScriptVerb::kFit);
  EXPECT_EQ(script.Where(), "session.txt:1");  // what an execution error is prefixed with
  try {
    script.Next();
    ADD_FAILURE() << "wiggle parsed";
  } catch (const ScriptError& e) {
    EXPECT_EQ(std::string(e.what()), "session.txt:4: unknown command 'wiggle'");
  }
  const std::optional<ScriptCommand> quit = script.Next();  // the reader goes on past it
  ASSERT_TRUE(quit);
  EXPECT_EQ(quit->verb, ScriptVerb::kQuit);
  EXPECT_EQ(script.Where(), "session.txt:5");
  EXPECT_TRUE(script.done());
  EXPECT_FALSE(script.Next());
}

TEST(ReviewScript, TrailingCommentsEndTheScript) {
  std::istringstream text("frames 2\n# done\n\n");
  ScriptReader script("s.txt", text);
  ASSERT_TRUE(script.Next());
  EXPECT_FALSE(script.done());  // two lines left, no command among them
  EXPECT_FALSE(script.Next());
  EXPECT_TRUE(script.done());
}

TEST(ReviewScript, TheReaderReadsAFileAndNamesOneItCannotOpen) {
  const io::testing::TempDir temp;
  io::testing::WriteFile(temp / "s.txt", "view 3.0 2.0 2\nframes 1\n");
  ScriptReader script(temp / "s.txt");
  ASSERT_TRUE(script.Next());
  const std::optional<ScriptCommand> frames = script.Next();
  ASSERT_TRUE(frames);
  EXPECT_EQ(frames->Arg<int>(0), 1);
  EXPECT_EQ(script.Where(), temp / "s.txt" + ":2");
  try {
    ScriptReader missing(temp / "none.txt");
    ADD_FAILURE() << "opened a missing script";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), temp / "none.txt" + ": cannot open the script");
  }
}

}  // namespace
}  // namespace flue::review
