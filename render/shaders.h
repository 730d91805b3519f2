#pragma once

// GLSL sources from shaders/, embedded at build time (cmake/embed_shaders.cmake).

#include <string_view>

namespace flue::render {

// The source of shaders/`name` (e.g. "unwrap_tile.vert"), nullptr if there is none.
const char* EmbeddedShader(std::string_view name);

}  // namespace flue::render
