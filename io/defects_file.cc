#include "io/defects_file.h"

#include <cmath>
#include <map>

#include "io/error.h"
#include "io/json_file.h"
#include "io/text_lines.h"

namespace flue::io {
namespace {

Eigen::Vector3d Point(const nlohmann::json& p) {
  if (!p.is_array() || p.size() != 3) throw InputError("expected [x, y, z]");
  const Eigen::Vector3d point(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>());
  if (!point.allFinite() || point.cwiseAbs().maxCoeff() > kMaxDefectCoordinateM)
    throw InputError("a position beyond +-" + FormatDouble(kMaxDefectCoordinateM) + " m");
  return point;
}

// An integer in [0, kMaxDefectId]: 2147483648 once became -2147483648 and 1e20
// anything at all.
std::int64_t Id(const nlohmann::json& id) {
  if (!id.is_number_integer() ||
      (id.is_number_unsigned() &&
       id.get<std::uint64_t>() > static_cast<std::uint64_t>(kMaxDefectId)) ||
      id.get<std::int64_t>() < 0 || id.get<std::int64_t>() > kMaxDefectId)
    throw InputError("id " + id.dump() + " is not an id (an integer 0.." +
                     std::to_string(kMaxDefectId) + ")");
  return id.get<std::int64_t>();
}

nlohmann::json Json(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

DefectsFile ReadDefectsFile(const std::string& path) {
  DefectsFile file;
  try {
    const nlohmann::json json = nlohmann::json::parse(ReadTextFile(path));
    if (json.contains("frame") && json["frame"].is_string()) file.frame = json["frame"];
    const nlohmann::json& defects = json.at("defects");
    if (!defects.is_array()) throw InputError("\"defects\" is not an array");
    std::map<std::int64_t, std::size_t> entry_of_id;
    for (std::size_t k = 0; k < defects.size(); ++k) {
      const nlohmann::json& d = defects[k];
      DefectEntry e;
      try {
        e.id = Id(d.at("id"));
        e.position_m = Point(d.at("position_m"));
        if (d.contains("inspection_pose")) {  // the view flue-review's operator chose
          const nlohmann::json& v = d["inspection_pose"];
          const double yaw = v.at("yaw_rad").get<double>();
          if (!std::isfinite(yaw)) throw InputError("yaw_rad is not finite");
          e.inspection_pose = InspectionPose{Point(v.at("position_m")), yaw};
        }
      } catch (const InputError& error) {
        throw InputError(path + ": defects[" + std::to_string(k) + "]: " + error.what());
      } catch (const nlohmann::json::exception& error) {
        throw InputError(path + ": defects[" + std::to_string(k) +
                         "]: expected {\"id\", \"position_m\": [x, y, z]}: " + error.what());
      }
      if (const auto [it, added] = entry_of_id.emplace(e.id, k); !added)
        throw InputError(path + ": defects[" + std::to_string(k) + "] has id " +
                         std::to_string(e.id) + ", as defects[" + std::to_string(it->second) +
                         "] has; ids must be unique");
      e.fields = d;
      for (const char* key : {"id", "position_m", "inspection_pose"}) e.fields.erase(key);
      file.defects.push_back(std::move(e));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(
        path + ": expected {\"defects\": [{\"id\", \"position_m\": [x, y, z]}, ...]}: " + e.what());
  }
  return file;
}

void WriteDefectsFile(const std::string& path, const DefectsFile& file) {
  nlohmann::json j = {{"frame", file.frame}, {"defects", nlohmann::json::array()}};
  for (const DefectEntry& e : file.defects) {
    nlohmann::json item = e.fields.is_object() ? e.fields : nlohmann::json::object();
    item["id"] = e.id;
    item["position_m"] = Json(e.position_m);
    if (e.inspection_pose)
      item["inspection_pose"] = {{"position_m", Json(e.inspection_pose->position_m)},
                                 {"yaw_rad", e.inspection_pose->yaw_rad}};
    j["defects"].push_back(std::move(item));
  }
  WriteJsonFile(path, j);
}

}  // namespace flue::io
