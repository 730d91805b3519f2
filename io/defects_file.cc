#include "io/defects_file.h"

#include "io/error.h"
#include "io/json_file.h"
#include "io/text_lines.h"

namespace flue::io {
namespace {

Eigen::Vector3d Point(const nlohmann::json& p) {
  return {p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>()};
}

nlohmann::json Json(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

DefectsFile ReadDefectsFile(const std::string& path) {
  DefectsFile file;
  try {
    const nlohmann::json json = nlohmann::json::parse(ReadTextFile(path));
    if (json.contains("frame") && json["frame"].is_string()) file.frame = json["frame"];
    for (const nlohmann::json& d : json.at("defects")) {
      DefectEntry e;
      e.id = d.at("id").get<std::int64_t>();
      e.position_m = Point(d.at("position_m"));
      if (d.contains("inspection_pose")) {  // the view flue-review's operator chose
        const nlohmann::json& v = d["inspection_pose"];
        e.inspection_pose =
            InspectionPose{Point(v.at("position_m")), v.at("yaw_rad").get<double>()};
      }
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
