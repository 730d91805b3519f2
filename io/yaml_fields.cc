#include "io/yaml_fields.h"

#include <cmath>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::io {

std::string YamlFields::Where(const YAML::Node& node) const {
  const YAML::Mark mark = node.Mark();
  if (mark.is_null() || mark.line < 0) return place_;
  return place_ + ":" + std::to_string(mark.line + 1);
}

void YamlFields::Error(const YAML::Node& node, const std::string& message) const {
  problems_.Error(Where(node), message);
}

std::optional<std::string> YamlFields::String(const YAML::Node& parent, const std::string& key,
                                              const std::string& context) const {
  const YAML::Node node = parent[key];
  if (!node) {
    Error(parent, context + ": missing key '" + key + "'");
    return std::nullopt;
  }
  if (!node.IsScalar()) {
    Error(node, context + "." + key + ": expected a string");
    return std::nullopt;
  }
  return node.Scalar();
}

std::optional<double> YamlFields::Scalar(const YAML::Node& node, const std::string& what) const {
  if (node.IsScalar()) {
    if (const auto v = ParseDouble(node.Scalar())) {
      if (std::isfinite(*v)) return v;
      Error(node, what + ": value '" + node.Scalar() + "' is not finite");
      return std::nullopt;
    }
  }
  Error(node, what + ": expected a number" +
                  (node.IsScalar() ? ", found '" + node.Scalar() + "'" : std::string()));
  return std::nullopt;
}

std::optional<double> YamlFields::Number(const YAML::Node& parent, const std::string& key,
                                         const std::string& context) const {
  const YAML::Node node = parent[key];
  if (!node) {
    Error(parent, context + ": missing key '" + key + "'");
    return std::nullopt;
  }
  return Scalar(node, context + "." + key);
}

std::optional<std::vector<double>> YamlFields::Numbers(const YAML::Node& parent,
                                                       const std::string& key,
                                                       const std::string& context,
                                                       int count) const {
  const YAML::Node node = parent[key];
  const std::string what = context + "." + key;
  if (!node) {
    Error(parent, context + ": missing key '" + key + "'");
    return std::nullopt;
  }
  if (!node.IsSequence() || (count >= 0 && static_cast<int>(node.size()) != count)) {
    Error(node, what + ": expected a list of " +
                    (count >= 0 ? std::to_string(count) + " " : std::string()) + "numbers" +
                    (node.IsSequence() ? ", found " + std::to_string(node.size()) : std::string()));
    return std::nullopt;
  }
  std::vector<double> values;
  for (const YAML::Node& item : node) {
    const auto v = Scalar(item, what);
    if (!v) return std::nullopt;
    values.push_back(*v);
  }
  return values;
}

std::optional<Eigen::Matrix4d> YamlFields::Matrix4(const YAML::Node& parent, const std::string& key,
                                                   const std::string& context) const {
  const YAML::Node node = parent[key];
  const std::string what = context + "." + key;
  if (!node) {
    Error(parent, context + ": missing key '" + key + "'");
    return std::nullopt;
  }
  Eigen::Matrix4d m;
  if (node.IsMap()) {  // EuRoC: {cols, rows, data}
    const auto data = Numbers(node, "data", what, 16);
    if (!data) return std::nullopt;
    for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = (*data)[i];
    return m;
  }
  if (!node.IsSequence() || node.size() != 4) {
    Error(node, what + ": expected a 4x4 matrix (four rows of four numbers)");
    return std::nullopt;
  }
  for (std::size_t r = 0; r < 4; ++r) {
    const YAML::Node row = node[r];
    if (!row.IsSequence() || row.size() != 4) {
      Error(row, what + ": row " + std::to_string(r + 1) + " must hold four numbers");
      return std::nullopt;
    }
    for (std::size_t c = 0; c < 4; ++c) {
      const auto v = Scalar(row[c], what);
      if (!v) return std::nullopt;
      m(static_cast<int>(r), static_cast<int>(c)) = *v;
    }
  }
  return m;
}

std::optional<YAML::Node> LoadYamlFile(const std::string& path, const std::string& place,
                                       Problems& problems) {
  std::string content;
  try {
    content = ReadTextFile(path);
  } catch (const IoError& e) {
    problems.Error(place, "cannot be read");
    return std::nullopt;
  }
  // OpenCV FileStorage writes "%YAML:1.0", which is not a valid YAML directive.
  // Blank it but keep the line so line numbers stay right.
  if (content.rfind("%YAML:", 0) == 0) content.replace(0, content.find('\n'), "");
  try {
    YAML::Node root = YAML::Load(content);
    if (!root.IsMap()) {
      problems.Error(place, "expected a YAML mapping at the top level");
      return std::nullopt;
    }
    return root;
  } catch (const YAML::Exception& e) {
    problems.Error(place + ":" + std::to_string(e.mark.line + 1), "YAML syntax: " + e.msg);
    return std::nullopt;
  }
}

}  // namespace flue::io
