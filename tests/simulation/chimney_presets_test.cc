#include "simulation/chimney_presets.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "io/error.h"
#include "simulation/embedded_presets.h"

namespace flue::sim {
namespace {

// The mock-up's embedded YAML with `from` replaced by `to` (which must occur in it).
std::string MockupWith(const std::string& from, const std::string& to) {
  std::string text = EmbeddedPreset("chimney_mockup.yaml");
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

// The message ParseChimneyPreset throws for `yaml_text`, empty where it throws none.
std::string ParseError(const std::string& yaml_text) {
  try {
    ParseChimneyPreset("broken", yaml_text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ChimneyPresets, EveryPresetLoads) {
  const std::vector<std::string> names = PresetNames();
  EXPECT_EQ(names, (std::vector<std::string>{"mockup", "industrial", "white"}));
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    ChimneyParams p;
    ASSERT_NO_THROW(p = PresetParams(name));
    EXPECT_EQ(p.preset, name);
    EXPECT_GT(p.z_max_m, p.z_min_m);
  }
  const ChimneyParams mockup = PresetParams("mockup");
  EXPECT_EQ(mockup.shape, ChimneyShape::kOctagon);
  EXPECT_EQ(mockup.masonry, Masonry::kStonework);
  EXPECT_EQ(mockup.door_panel, 2);
  EXPECT_FALSE(mockup.ladder_theta_rad);
  const ChimneyParams industrial = PresetParams("industrial");
  EXPECT_EQ(industrial.rusty_panel, -1);
  ASSERT_TRUE(industrial.ladder_theta_rad);
  // Degrees in the file, to the very double the renders were made with.
  EXPECT_EQ(*industrial.ladder_theta_rad, 200.0 * M_PI / 180.0);
  EXPECT_TRUE(PresetParams("white").plain_white);
}

TEST(ChimneyPresets, UnknownNameListsThePresets) {
  try {
    PresetParams("hexagon");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "unknown chimney preset 'hexagon' (presets: mockup, industrial, white)");
  }
}

TEST(ChimneyPresets, BadFieldsAreNamed) {
  EXPECT_EQ(ParseError(MockupWith("joint_m: 0.01", "joint_m: wide")),
            "chimney preset 'broken' (line 20): field 'joint_m' must be a number, found 'wide'");
  EXPECT_EQ(ParseError(MockupWith("grain: 0.36", "")),
            "chimney preset 'broken': field 'grain' is missing");
  EXPECT_EQ(ParseError(MockupWith("shape: octagon", "shape: hexagon")),
            "chimney preset 'broken' (line 9): field 'shape' must be one of octagon, cone, found "
            "'hexagon'");
  EXPECT_EQ(ParseError(MockupWith("soot: false", "soot: no")),
            "chimney preset 'broken' (line 22): field 'soot' must be true or false, found 'no'");
  EXPECT_EQ(ParseError(MockupWith("door_panel: 2", "door_panel: 8")),
            "chimney preset 'broken' (line 25): field 'door_panel' must be an octagon panel, 0 to "
            "7, or null");
  EXPECT_EQ(ParseError(MockupWith("element_h_m: 0.49", "element_h_m: 0")),
            "chimney preset 'broken' (line 19): field 'element_h_m' must be > 0");
  EXPECT_EQ(ParseError(MockupWith("joint_m:", "jont_m:")),
            "chimney preset 'broken': field 'joint_m' is missing");
  EXPECT_EQ(ParseError(MockupWith("grain:", "grain: 0.36\ngrian:")),
            "chimney preset 'broken' (line 28): field 'grian' is unknown");
  EXPECT_NE(ParseError("shape: [octagon").find("chimney preset 'broken' (line"), std::string::npos);
  EXPECT_EQ(ParseError("- octagon\n"),
            "chimney preset 'broken': expected a YAML mapping of fields");
}

}  // namespace
}  // namespace flue::sim
