#include "simulation/preset_fields.h"

#include <cmath>
#include <limits>

#include <yaml-cpp/yaml.h>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::sim {

struct PresetFields::Yaml {
  YAML::Node root;
  // Where `node` is, for messages: " (line 12)", or nothing where yaml-cpp has no mark.
  static std::string Line(const YAML::Node& node) {
    const YAML::Mark mark = node.Mark();
    return mark.is_null() || mark.line < 0 ? "" : " (line " + std::to_string(mark.line + 1) + ")";
  }
};

PresetFields::PresetFields(std::string what, std::string_view yaml_text)
    : what_(std::move(what)), yaml_(std::make_unique<Yaml>()) {
  try {
    yaml_->root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw InputError(what_ + " (line " + std::to_string(e.mark.line + 1) +
                     "): YAML syntax: " + e.msg);
  }
  if (!yaml_->root.IsMap()) throw InputError(what_ + ": expected a YAML mapping of fields");
}

PresetFields::~PresetFields() = default;

void PresetFields::Fail(const std::string& key, const std::string& message) const {
  const YAML::Node& root = yaml_->root;  // const: a lookup adds no key
  const YAML::Node node = root[key];
  throw InputError(what_ + (node.IsDefined() ? Yaml::Line(node) : "") + ": field '" + key + "' " +
                   message);
}

std::optional<std::string> PresetFields::Scalar(const std::string& key) {
  const YAML::Node& root = yaml_->root;
  const YAML::Node node = root[key];
  if (!node.IsDefined()) throw InputError(what_ + ": field '" + key + "' is missing");
  read_.insert(key);
  if (node.IsNull()) return std::nullopt;
  if (!node.IsScalar()) Fail(key, "must be a single value");
  return node.Scalar();
}

std::optional<double> PresetFields::NumberOrNull(const std::string& key) {
  const std::optional<std::string> text = Scalar(key);
  if (!text) return std::nullopt;
  const std::optional<double> value = io::ParseDouble(*text);
  if (!value || !std::isfinite(*value)) Fail(key, "must be a number, found '" + *text + "'");
  return value;
}

std::optional<int> PresetFields::IntegerOrNull(const std::string& key) {
  const std::optional<std::string> text = Scalar(key);
  if (!text) return std::nullopt;
  const std::optional<std::int64_t> value = io::ParseInt64(*text);
  if (!value || *value < std::numeric_limits<int>::min() ||
      *value > std::numeric_limits<int>::max()) {
    Fail(key, "must be an integer, found '" + *text + "'");
  }
  return static_cast<int>(*value);
}

double PresetFields::Number(const std::string& key) {
  const std::optional<double> value = NumberOrNull(key);
  if (!value) Fail(key, "must be a number, found null");
  return *value;
}

int PresetFields::Integer(const std::string& key) {
  const std::optional<int> value = IntegerOrNull(key);
  if (!value) Fail(key, "must be an integer, found null");
  return *value;
}

bool PresetFields::Bool(const std::string& key) {
  const std::optional<std::string> text = Scalar(key);
  if (text == "true") return true;
  if (text == "false") return false;
  Fail(key, "must be true or false, found '" + text.value_or("null") + "'");
}

std::size_t PresetFields::ChoiceIndex(const std::string& key,
                                      const std::vector<std::string>& names) {
  const std::optional<std::string> text = Scalar(key);
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (text == names[i]) return i;
    list += (i == 0 ? "" : ", ") + names[i];
  }
  Fail(key, "must be one of " + list + ", found '" + text.value_or("null") + "'");
}

void PresetFields::CheckAllRead() const {
  for (const auto& entry : yaml_->root) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : "?";
    if (read_.count(key) == 0) {
      throw InputError(what_ + Yaml::Line(entry.first) + ": field '" + key + "' is unknown");
    }
  }
}

}  // namespace flue::sim
