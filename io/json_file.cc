#include "io/json_file.h"

#include "io/text_table.h"

namespace flue::io {

void WriteJsonFile(const std::string& path, const nlohmann::json& json, int indent) {
  std::ofstream out = OpenForWriting(path);
  out << json.dump(indent) << "\n";
  CloseChecked(out, path);
}

}  // namespace flue::io
