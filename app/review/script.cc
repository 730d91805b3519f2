#include "app/review/script.h"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace flue::review {
namespace {

ScriptArgSpec Arg(ScriptArgType type, std::string usage, std::string expected) {
  return {type, std::move(usage), std::move(expected), {}};
}

// An on|off switch: any word other than "on" is off, as scripts have always
// been read.
ScriptArgSpec Switch() { return Arg(ScriptArgType::kWord, "on|off", "on or off"); }

// A frame count: at least `min`, at most kMaxScriptFrames, so a script
// always ends.
ScriptArgSpec Frames(std::string usage, double min) {
  ScriptArgSpec spec = Arg(ScriptArgType::kInt, std::move(usage), "a frame count");
  spec.min = min;
  spec.max = kMaxScriptFrames;
  return spec;
}

// Stream extraction, as the mouse's numbers and scripts have always been
// read: "3.5" is the int 3 and leaves ".5" for the next argument.
template <typename Value>
ScriptValue Extract(std::istream& in, const std::string& command, const ScriptArgSpec& spec) {
  Value v{};
  if (!(in >> v)) throw InputError("expected " + spec.expected);
  if (!(static_cast<double>(v) >= spec.min && static_cast<double>(v) <= spec.max)) {
    std::ostringstream message;
    message << command << " '" << v << "': expected " << spec.expected << " in " << spec.min << ".."
            << spec.max;
    throw InputError(message.str());
  }
  return v;
}

ScriptValue ReadArg(std::istream& in, const std::string& command, const ScriptArgSpec& spec) {
  using T = ScriptArgType;
  switch (spec.type) {
    case T::kInt:
      return Extract<int>(in, command, spec);
    case T::kIndex:
      return Extract<std::size_t>(in, command, spec);
    case T::kId:
      return Extract<std::int64_t>(in, command, spec);
    case T::kDouble:
      return Extract<double>(in, command, spec);
    case T::kFloat:
      return Extract<float>(in, command, spec);
    case T::kWord: {
      std::string word;
      if (!(in >> word)) throw InputError("expected " + spec.expected);
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), word) == spec.choices.end())
        throw InputError(command + " '" + word + "': expected " + spec.expected);
      return word;
    }
    case T::kRest: {
      std::string rest;
      std::getline(in >> std::ws, rest);
      return rest;
    }
  }
  return {};
}

}  // namespace

const std::vector<ScriptCommandSpec>& ScriptCommands() {
  using T = ScriptArgType;
  using V = ScriptVerb;
  static const std::vector<ScriptCommandSpec> commands = {
      {V::kFit, "fit", {}},
      // Centre and scale.
      {V::kView,
       "view",
       {Arg(T::kDouble, "U", "u in metres"), Arg(T::kDouble, "V", "v in metres"),
        Arg(T::kDouble, "MM_PER_PX", "mm per screen pixel")}},
      {V::kPan, "pan", {Arg(T::kDouble, "DX", "dx"), Arg(T::kDouble, "DY", "dy")}},
      {V::kZoom, "zoom", {Arg(T::kDouble, "F", "a factor")}},
      {V::kLayer,
       "layer",
       {{T::kWord, "colour|deviation", "colour or deviation", {"colour", "deviation"}},
        Arg(T::kFloat, "OPACITY", "an opacity 0..1")}},
      {V::kGrid, "grid", {Switch()}},
      {V::kMode,
       "mode",
       {{T::kWord, "pan|point|box", "pan, point or box", {"pan", "point", "box"}}}},
      {V::kCategory, "category", {Arg(T::kWord, "C", "a category")}},
      {V::kSeverity, "severity", {Arg(T::kInt, "N", "a severity")}},
      {V::kNote, "note", {Arg(T::kRest, "TEXT", "a note")}},
      // Screen pixels, as the mouse.
      {V::kClick, "click", {Arg(T::kDouble, "X", "x"), Arg(T::kDouble, "Y", "y")}},
      {V::kDrag,
       "drag",
       {Arg(T::kDouble, "X0", "x0"), Arg(T::kDouble, "Y0", "y0"), Arg(T::kDouble, "X1", "x1"),
        Arg(T::kDouble, "Y1", "y1")}},
      {V::kInspect, "inspect", {Arg(T::kDouble, "X", "x"), Arg(T::kDouble, "Y", "y")}},
      {V::kChooseImage, "choose-image", {Arg(T::kIndex, "K", "an index")}},
      {V::kSelect, "select", {Arg(T::kId, "ID", "a defect id")}},
      {V::kRemove, "remove", {}},
      {V::kUndo, "undo", {}},
      // Defect suggestions: find them on the project's wall (as the button;
      // the script waits for the run), step through the open ones by score.
      {V::kFindSuggestions, "find-suggestions", {}},
      {V::kSuggestion, "suggestion", {{T::kWord, "next|prev", "next or prev", {"next", "prev"}}}},
      // A key press, through the window's own key handling (Enter accepts the
      // suggestion, Delete rejects it or removes the selected defect, the
      // arrows step through suggestions, F fits the wall).
      {V::kKey,
       "key",
       {{T::kWord,
         "enter|delete|up|down|left|right|f",
         "enter, delete, up, down, left, right or f",
         {"enter", "delete", "up", "down", "left", "right", "f"}}}},
      {V::kView3d, "view3d", {Switch()}},
      {V::kOrbit,
       "orbit",
       {Arg(T::kDouble, "YAW", "yaw in degrees"), Arg(T::kDouble, "PITCH", "pitch in degrees"),
        Arg(T::kDouble, "DIST", "distance in metres")}},
      {V::kOctagonal, "octagonal", {Switch()}},
      {V::kPlan, "plan", {}},
      {V::kExportPlan, "export-plan", {Arg(T::kWord, "DIR", "a folder")}},
      {V::kUpload, "upload", {Arg(T::kWord, "udp:HOST:PORT", "udp:HOST:PORT")}},
      {V::kExpectOpen, "expect-open", {}},
      {V::kFrames, "frames", {Frames("N", 0)}},
      {V::kScreenshot, "screenshot", {Arg(T::kWord, "FILE.png", "a PNG path")}},
      {V::kBenchPan,
       "bench-pan",
       {Frames("FRAMES", 1), Arg(T::kDouble, "DX", "dx"), Arg(T::kDouble, "DY", "dy")}},
      {V::kQuit, "quit", {}},
  };
  return commands;
}

std::string ScriptUsage() {
  std::string out;
  for (const ScriptCommandSpec& c : ScriptCommands()) {
    if (!out.empty()) out += ", ";
    out += c.name;
    for (const ScriptArgSpec& a : c.args) out += " " + a.usage;
  }
  return out;
}

std::optional<ScriptCommand> ParseScriptLine(const std::string& line) {
  std::istringstream in(line);
  std::string name;
  if (!(in >> name) || name[0] == '#') return std::nullopt;
  const std::vector<ScriptCommandSpec>& commands = ScriptCommands();
  const auto spec = std::find_if(commands.begin(), commands.end(),
                                 [&](const ScriptCommandSpec& c) { return c.name == name; });
  if (spec == commands.end()) throw InputError("unknown command '" + name + "'");
  ScriptCommand command{spec->verb, {}};
  for (const ScriptArgSpec& a : spec->args) command.args.push_back(ReadArg(in, name, a));
  return command;
}

ScriptReader::ScriptReader(const std::string& path) : name_(path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the script");
  for (std::string line; std::getline(in, line);) lines_.push_back(line);
}

ScriptReader::ScriptReader(std::string name, std::istream& in) : name_(std::move(name)) {
  for (std::string line; std::getline(in, line);) lines_.push_back(line);
}

std::optional<ScriptCommand> ScriptReader::Next() {
  while (!done()) {
    const std::string& line = lines_[line_++];
    try {
      if (std::optional<ScriptCommand> command = ParseScriptLine(line)) return command;
    } catch (const InputError& e) {
      throw ScriptError(Where() + ": " + e.what());
    }
  }
  return std::nullopt;
}

std::string ScriptReader::Where() const { return name_ + ":" + std::to_string(line_); }

}  // namespace flue::review
