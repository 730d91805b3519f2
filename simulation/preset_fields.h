#pragma once

// Typed access to the fields of a simulator preset (resources/presets/*.yaml: one YAML mapping
// of scalars), for the preset parsers (ParseChimneyPreset). Every error is a flue::InputError
// naming the preset, the field and, where there is one, its line.

#include <initializer_list>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace flue::sim {

class PresetFields {
 public:
  // `what` names the preset in messages ("chimney preset 'mockup'"). Throws flue::InputError
  // when `yaml_text` is not YAML or not a mapping.
  PresetFields(std::string what, std::string_view yaml_text);
  ~PresetFields();

  // Each throws flue::InputError when `key` is missing or its value is not of the type.
  double Number(const std::string& key);  // finite
  int Integer(const std::string& key);
  bool Bool(const std::string& key);  // true or false
  // nullopt where the value is null (written `null` or `~`).
  std::optional<double> NumberOrNull(const std::string& key);
  std::optional<int> IntegerOrNull(const std::string& key);
  // The value of `choices` whose name the field holds.
  template <typename T>
  T Choice(const std::string& key, std::initializer_list<std::pair<const char*, T>> choices) {
    std::vector<std::string> names;
    for (const auto& choice : choices) names.emplace_back(choice.first);
    return (choices.begin() + ChoiceIndex(key, names))->second;
  }
  // Throws flue::InputError for the first field that no call above read (misspelt or unknown).
  void CheckAllRead() const;

  // Throws flue::InputError: `message` about field `key` (a value out of range).
  [[noreturn]] void Fail(const std::string& key, const std::string& message) const;

 private:
  struct Yaml;
  std::size_t ChoiceIndex(const std::string& key, const std::vector<std::string>& names);
  // The field's scalar text; nullopt for null. Throws where it is missing or not a scalar.
  std::optional<std::string> Scalar(const std::string& key);

  std::string what_;
  std::unique_ptr<Yaml> yaml_;
  std::set<std::string> read_;
};

}  // namespace flue::sim
