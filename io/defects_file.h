#pragma once

// defects.json: defects in the chimney frame, as the simulator writes its
// ground truth, `flue defects export` writes a project's, and `flue plan
// reinspect` reads them:
//   {"frame": TEXT,
//    "defects": [{"id": N, "position_m": [x, y, z],
//                 "inspection_pose": {"position_m": [x, y, z], "yaw_rad": a},  (optional)
//                 ...further fields: type, theta_deg, u_m, v_m, size_m, depth_mm, category,
//                    severity, note, ...}]}

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace flue::io {

// The pose the reinspection flies to: the camera centre and the heading of its
// optical axis (rad, counter-clockwise from +x), chimney frame.
struct InspectionPose {
  Eigen::Vector3d position_m{0, 0, 0};
  double yaw_rad = 0;
};

struct DefectEntry {
  std::int64_t id = 0;
  Eigen::Vector3d position_m{0, 0, 0};  // on the wall, chimney frame
  std::optional<InspectionPose> inspection_pose;
  // Every other field of the entry, written and read back as it is.
  nlohmann::json fields = nlohmann::json::object();
};

struct DefectsFile {
  std::string frame;  // how the chimney frame was defined, for a reader
  std::vector<DefectEntry> defects;
};

// Limits of what ReadDefectsFile takes: ids fit the int the planner numbers
// poses with; positions are metres in the chimney frame.
inline constexpr std::int64_t kMaxDefectId = 2147483647;
inline constexpr double kMaxDefectCoordinateM = 1e6;

// flue::InputError naming the file, the entry and what is wrong when it is not
// a defects.json (no "defects" array, an entry without id or position_m, an id
// that is not an integer 0..kMaxDefectId or is given twice, a position that is
// not finite or beyond kMaxDefectCoordinateM).
DefectsFile ReadDefectsFile(const std::string& path);
// flue::IoError when writing fails.
void WriteDefectsFile(const std::string& path, const DefectsFile& file);

}  // namespace flue::io
