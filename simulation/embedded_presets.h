#pragma once

// The simulator's presets, resources/presets/*.yaml, embedded at build time
// (cmake/embed_resources.cmake, listed in simulation/CMakeLists.txt).

#include <string_view>
#include <vector>

namespace flue::sim {

// The text of resources/presets/`file_name` (e.g. "chimney_mockup.yaml"), nullptr if there is
// none.
const char* EmbeddedPreset(std::string_view file_name);
// The embedded files' names, in the order simulation/CMakeLists.txt lists them.
std::vector<std::string_view> EmbeddedPresetNames();

}  // namespace flue::sim
