#pragma once

// JSON files at flue's boundaries (summaries, plans, ground truth): one writer
// so every one is written, flushed and checked the same way, and one reader.

#include <string>

#include <nlohmann/json.hpp>

namespace flue::io {

// Writes `json` indented, with a final newline; flue::IoError when it fails.
void WriteJsonFile(const std::string& path, const nlohmann::json& json, int indent = 2);

// The parsed file; flue::IoError when it cannot be opened, flue::InputError
// naming it when it is not JSON.
nlohmann::json ReadJsonFile(const std::string& path);

}  // namespace flue::io
