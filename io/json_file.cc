#include "io/json_file.h"

#include <fstream>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::io {

void WriteJsonFile(const std::string& path, const nlohmann::json& json, int indent) {
  std::ofstream out = OpenForWriting(path);
  out << json.dump(indent) << "\n";
  CloseChecked(out, path);
}

nlohmann::json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + e.what() + ")");
  }
}

}  // namespace flue::io
