#pragma once

// flue-review's --script language, without GL or ImGui: one table of the
// commands (name, arguments, what each argument is), the parser that turns a
// line into a command with typed arguments, and a reader that walks a
// script's lines and names FILE:LINE in its errors. The window executes the
// commands; --help's list is written from the same table, so the parser, the
// window and the help cannot drift apart (a command in the table that the
// window does not handle is a -Wswitch warning there).
//
// A line is a command and its arguments separated by white space. Blank lines
// and lines whose first word starts with '#' are skipped; words after a
// command's last argument are ignored.

#include <cstdint>
#include <istream>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "io/error.h"

namespace flue::review {

enum class ScriptVerb {
  kFit,
  kView,
  kPan,
  kZoom,
  kLayer,
  kGrid,
  kMode,
  kCategory,
  kSeverity,
  kNote,
  kClick,
  kDrag,
  kInspect,
  kChooseImage,
  kSelect,
  kRemove,
  kUndo,
  kFindSuggestions,
  kSuggestion,
  kKey,
  kView3d,
  kOrbit,
  kOctagonal,
  kPlan,
  kExportPlan,
  kUpload,
  kExpectOpen,
  kFrames,
  kScreenshot,
  kBenchPan,
  kQuit,
};

// How an argument is read: numbers with the stream extraction of their C++
// type (int, std::size_t, std::int64_t, double, float), a word, or the rest
// of the line (white space kept, possibly empty).
enum class ScriptArgType { kInt, kIndex, kId, kDouble, kFloat, kWord, kRest };

struct ScriptArgSpec {
  ScriptArgType type = ScriptArgType::kWord;
  std::string usage;     // in --help: "U", "on|off"
  std::string expected;  // the error when it is missing or unreadable: "expected " + this
  // A word's accepted values; empty: any word. Another is the error
  // "COMMAND 'WORD': expected " + `expected`.
  std::vector<std::string> choices;
  // A number's accepted range, both ends included; another is the error
  // "COMMAND 'VALUE': expected " + `expected` + " in MIN..MAX". A frame count
  // of -1 once waited for ever.
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

struct ScriptCommandSpec {
  ScriptVerb verb = ScriptVerb::kQuit;
  std::string name;
  std::vector<ScriptArgSpec> args;
};

// The most frames `frames` waits and `bench-pan` draws (half an hour at 60
// Hz): a count of -1 once waited for ever.
inline constexpr int kMaxScriptFrames = 100000;

// Every command, in the order --help lists them.
const std::vector<ScriptCommandSpec>& ScriptCommands();

// "fit, view U V MM_PER_PX, ..., quit": each command with its arguments.
std::string ScriptUsage();

// One argument's value, of the type its ScriptArgType names (a word and the
// rest of the line are strings).
using ScriptValue = std::variant<int, std::size_t, std::int64_t, double, float, std::string>;

struct ScriptCommand {
  ScriptVerb verb = ScriptVerb::kQuit;
  std::vector<ScriptValue> args;  // one per ScriptArgSpec, in order

  // Argument i as its type; std::bad_variant_access when the table says
  // otherwise (a programming error, not the script's).
  template <typename T>
  const T& Arg(std::size_t i) const {
    return std::get<T>(args.at(i));
  }
};

// One line; nullopt for a blank line or a comment. flue::InputError (without
// a place) for an unknown command ("unknown command 'wiggle'"), a missing or
// unreadable argument ("expected a frame count") or a word not among its
// choices ("mode 'lasso': expected pan, point or box").
std::optional<ScriptCommand> ParseScriptLine(const std::string& line);

// A script's error, its message starting with "FILE:LINE: ".
class ScriptError : public InputError {
 public:
  using InputError::InputError;
};

// A script read one command at a time: a session runs commands between
// frames, so a line's error shows when the line is reached, after the lines
// before it ran.
class ScriptReader {
 public:
  // Reads the file. flue::InputError "PATH: cannot open the script".
  explicit ScriptReader(const std::string& path);
  // Reads `in` to its end; `name` stands for the file in messages.
  ScriptReader(std::string name, std::istream& in);

  // The next command, skipping blank lines and comments; nullopt at the end.
  // ScriptError "NAME:LINE: ..." for a line ParseScriptLine rejects.
  std::optional<ScriptCommand> Next();
  bool done() const { return line_ >= lines_.size(); }
  // "NAME:LINE" of the line Next read last, for the errors its command's
  // execution throws.
  std::string Where() const;

 private:
  std::string name_;
  std::vector<std::string> lines_;
  std::size_t line_ = 0;  // lines read; the last one read is number line_
};

}  // namespace flue::review
