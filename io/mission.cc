#include "io/mission.h"

#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/json_file.h"
#include "io/text_lines.h"

namespace flue::io {

namespace {

constexpr int kQgcFirmwarePx4 = 12;       // MAV_AUTOPILOT_PX4
constexpr int kQgcFirmwareArduPilot = 3;  // MAV_AUTOPILOT_ARDUPILOTMEGA
constexpr int kMavTypeQuadrotor = 2;

}  // namespace

void WriteQgcPlan(const std::string& path, const Mission& mission) {
  nlohmann::json items = nlohmann::json::array();
  int jump_id = 1;
  for (const MissionItem& item : mission.items) {
    const bool global = item.frame == kMavFrameGlobalRelativeAlt;
    nlohmann::json j = {
        {"autoContinue", item.autocontinue},
        {"command", item.command},
        {"doJumpId", jump_id++},
        {"frame", item.frame},
        {"params",
         {item.params[0], item.params[1], item.params[2], item.params[3],
          global ? item.latitude_deg : 0.0, global ? item.longitude_deg : 0.0,
          global ? static_cast<double>(item.altitude_m) : 0.0}},
        {"type", "SimpleItem"},
    };
    if (global) {
      j["AMSLAltAboveTerrain"] = nullptr;
      j["Altitude"] = item.altitude_m;
      j["AltitudeMode"] = 1;  // relative to home
    }
    items.push_back(j);
  }
  const nlohmann::json plan = {
      {"fileType", "Plan"},
      {"geoFence",
       {{"circles", nlohmann::json::array()},
        {"polygons", nlohmann::json::array()},
        {"version", 2}}},
      {"groundStation", "QGroundControl"},
      {"mission",
       {{"cruiseSpeed", mission.cruise_speed_mps},
        {"firmwareType",
         mission.autopilot == Autopilot::kPx4 ? kQgcFirmwarePx4 : kQgcFirmwareArduPilot},
        {"globalPlanAltitudeMode", 1},
        {"hoverSpeed", mission.hover_speed_mps},
        {"items", items},
        {"plannedHomePosition",
         {mission.home.latitude_deg, mission.home.longitude_deg, mission.home.altitude_m}},
        {"vehicleType", kMavTypeQuadrotor},
        {"version", 2}}},
      {"rallyPoints", {{"points", nlohmann::json::array()}, {"version", 2}}},
      {"version", 1},
  };
  WriteJsonFile(path, plan, 4);
}

Mission ReadQgcPlan(const std::string& path) {
  nlohmann::json plan;
  try {
    plan = nlohmann::json::parse(ReadTextFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not JSON: " + e.what());
  }
  if (plan.value("fileType", "") != "Plan" || !plan.contains("mission")) {
    throw InputError(path +
                     ": not a QGroundControl plan (fileType must be \"Plan\", with a mission)");
  }
  Mission m;
  try {
    const auto& mission = plan.at("mission");
    m.cruise_speed_mps = mission.value("cruiseSpeed", 1.5);
    m.hover_speed_mps = mission.value("hoverSpeed", 1.5);
    m.autopilot = mission.value("firmwareType", kQgcFirmwarePx4) == kQgcFirmwareArduPilot
                      ? Autopilot::kArduPilot
                      : Autopilot::kPx4;
    const auto& home = mission.at("plannedHomePosition");
    m.home = {home.at(0).get<double>(), home.at(1).get<double>(), home.at(2).get<double>()};
    int index = 0;
    for (const auto& j : mission.at("items")) {
      if (j.value("type", "") != "SimpleItem") {
        throw InputError(path + ": mission item " + std::to_string(index) + " is a " +
                         j.value("type", "?") + "; only SimpleItem is supported");
      }
      MissionItem item;
      item.command = j.at("command").get<std::uint16_t>();
      item.frame = j.at("frame").get<std::uint8_t>();
      item.autocontinue = j.value("autoContinue", true);
      const auto& p = j.at("params");
      for (int i = 0; i < 4; ++i) item.params[i] = p.at(i).is_null() ? 0.0f : p.at(i).get<float>();
      item.latitude_deg = p.at(4).is_null() ? 0.0 : p.at(4).get<double>();
      item.longitude_deg = p.at(5).is_null() ? 0.0 : p.at(5).get<double>();
      item.altitude_m = p.at(6).is_null() ? 0.0f : p.at(6).get<float>();
      m.items.push_back(item);
      ++index;
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": malformed mission: " + e.what());
  }
  return m;
}

}  // namespace flue::io
