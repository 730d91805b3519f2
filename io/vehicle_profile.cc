#include "io/vehicle_profile.h"

#include "io/error.h"
#include "io/problem.h"
#include "io/yaml_fields.h"

namespace flue::io {

VehicleProfile ReadVehicleProfile(const std::string& path) {
  Problems problems;
  const std::optional<YAML::Node> root = LoadYamlFile(path, path, problems);
  problems.ThrowIfErrors(path);
  const YamlFields fields(path, problems);
  VehicleProfile v;
  if (const auto name = fields.String(*root, "name", "vehicle")) v.name = *name;
  const auto positive = [&](const char* key, double& out) {
    if (const auto value = fields.Number(*root, key, "vehicle")) {
      if (*value > 0) {
        out = *value;
      } else {
        fields.Error((*root)[key], std::string(key) + " must be positive");
      }
    }
  };
  positive("max_speed_mps", v.max_speed_mps);
  positive("max_yaw_rate_deg_s", v.max_yaw_rate_deg_s);
  positive("battery_time_s", v.battery_time_s);
  positive("footprint_radius_m", v.footprint_radius_m);
  positive("camera_exposure_s", v.camera_exposure_s);
  positive("wall_clearance_m", v.wall_clearance_m);
  problems.ThrowIfErrors(path);
  return v;
}

}  // namespace flue::io
