#pragma once

// Typed access to YAML calibration fields that reports a missing key or a wrong
// type as a Problem with the file and line, instead of a yaml-cpp exception.
// Internal to io.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "io/problem.h"

namespace flue::io {

class YamlFields {
 public:
  YamlFields(std::string place, Problems& problems)
      : place_(std::move(place)), problems_(problems) {}

  // "camchain.yaml:12" for the node's line, or just the file name.
  std::string Where(const YAML::Node& node) const;
  void Error(const YAML::Node& node, const std::string& message) const;

  // Each returns nullopt (and records an error) when `key` is missing or has the
  // wrong type; `context` prefixes the key in messages ("cam0").
  std::optional<std::string> String(const YAML::Node& parent, const std::string& key,
                                    const std::string& context) const;
  std::optional<double> Number(const YAML::Node& parent, const std::string& key,
                               const std::string& context) const;
  // A list of exactly `count` numbers (any count when count < 0).
  std::optional<std::vector<double>> Numbers(const YAML::Node& parent, const std::string& key,
                                             const std::string& context, int count) const;
  // A 4x4 matrix, as Kalibr writes it (four rows of four) or as EuRoC does
  // ({rows: 4, cols: 4, data: [16 numbers, row-major]}).
  std::optional<Eigen::Matrix4d> Matrix4(const YAML::Node& parent, const std::string& key,
                                         const std::string& context) const;

 private:
  std::optional<double> Scalar(const YAML::Node& node, const std::string& what) const;

  std::string place_;
  Problems& problems_;
};

// Parses a YAML file; records a problem (with line) and returns nullopt when it
// cannot be read or parsed. Accepts OpenCV's "%YAML:1.0" first line.
std::optional<YAML::Node> LoadYamlFile(const std::string& path, const std::string& place,
                                       Problems& problems);

}  // namespace flue::io
