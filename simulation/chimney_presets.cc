#include "simulation/chimney_presets.h"

#include <cmath>

#include "io/error.h"
#include "simulation/embedded_presets.h"
#include "simulation/preset_fields.h"

namespace flue::sim {

namespace {

// resources/presets/chimney_<name>.yaml
constexpr std::string_view kPrefix = "chimney_", kSuffix = ".yaml";

}  // namespace

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const std::string_view file : EmbeddedPresetNames()) {
    if (file.starts_with(kPrefix) && file.ends_with(kSuffix)) {
      names.emplace_back(
          file.substr(kPrefix.size(), file.size() - kPrefix.size() - kSuffix.size()));
    }
  }
  return names;
}

ChimneyParams PresetParams(const std::string& name) {
  const char* text = EmbeddedPreset(std::string(kPrefix) + name + std::string(kSuffix));
  if (text == nullptr) {
    std::string names;
    for (const std::string& n : PresetNames()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("unknown chimney preset '" + name + "' (presets: " + names + ")");
  }
  return ParseChimneyPreset(name, text);
}

ChimneyParams ParseChimneyPreset(const std::string& name, std::string_view yaml_text) {
  PresetFields f("chimney preset '" + name + "'", yaml_text);
  auto positive = [&](const std::string& key) {
    const double v = f.Number(key);
    if (!(v > 0)) f.Fail(key, "must be > 0");
    return v;
  };
  auto not_negative = [&](const std::string& key) {
    const double v = f.Number(key);
    if (v < 0) f.Fail(key, "must be >= 0");
    return v;
  };
  auto panel = [&](const std::string& key) {
    const std::optional<int> v = f.IntegerOrNull(key);
    if (v && (*v < 0 || *v > 7)) f.Fail(key, "must be an octagon panel, 0 to 7, or null");
    return v.value_or(-1);
  };
  ChimneyParams p;
  p.preset = name;
  p.shape = f.Choice<ChimneyShape>(
      "shape", {{"octagon", ChimneyShape::kOctagon}, {"cone", ChimneyShape::kCone}});
  p.inradius_bottom_m = positive("inradius_bottom_m");
  p.inradius_top_m = positive("inradius_top_m");
  p.full_height_m = positive("full_height_m");
  p.z_min_m = not_negative("z_min_m");
  p.z_max_m = f.Number("z_max_m");
  if (!(p.z_max_m > p.z_min_m)) f.Fail("z_max_m", "must be above z_min_m");
  p.ovality = not_negative("ovality");
  if (!(p.ovality < 0.5)) f.Fail("ovality", "must be below 0.5");
  p.ovality_angle_rad = f.Number("ovality_angle_rad");
  p.masonry = f.Choice<Masonry>("masonry",
                                {{"stonework", Masonry::kStonework}, {"brick", Masonry::kBrick}});
  p.element_w_m = positive("element_w_m");
  p.element_h_m = positive("element_h_m");
  p.joint_m = not_negative("joint_m");
  p.joint_depth_m = not_negative("joint_depth_m");
  p.soot = f.Bool("soot");
  // Degrees in the file; converted as deg * pi / 180, in that order (a render depends on the
  // angle's last bit).
  if (const std::optional<double> deg = f.NumberOrNull("ladder_theta_deg")) {
    p.ladder_theta_rad = *deg * M_PI / 180.0;
  }
  p.rusty_panel = panel("rusty_panel");
  p.door_panel = panel("door_panel");
  p.plain_white = f.Bool("plain_white");
  p.grain = not_negative("grain");
  f.CheckAllRead();
  return p;
}

}  // namespace flue::sim
