# flue_render: the GL context (OSMesa headless, GLFW on a desktop), embedded
# shaders and the wall tile renderer. With the GUI, the only code that touches
# OpenGL; it depends on io alone.
find_package(glfw3 3.3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

file(GLOB FLUE_SHADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.vert
     ${PROJECT_SOURCE_DIR}/shaders/*.frag ${PROJECT_SOURCE_DIR}/shaders/*.comp)
string(REPLACE ";" "|" FLUE_SHADER_LIST "${FLUE_SHADERS}")
set(FLUE_SHADERS_CC ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cc)
add_custom_command(
  OUTPUT ${FLUE_SHADERS_CC}
  COMMAND ${CMAKE_COMMAND} "-DINPUTS=${FLUE_SHADER_LIST}" -DOUTPUT=${FLUE_SHADERS_CC}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${FLUE_SHADERS} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding shaders/"
  VERBATIM)

add_library(flue_render
  gl_context.cc
  gl_functions.cc
  gl_tile_renderer.cc
  shader_program.cc
  wall_tiles.cc
  ${FLUE_SHADERS_CC}
)
target_include_directories(flue_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_render PUBLIC flue_io opencv_core
  PRIVATE flue_warnings glfw PkgConfig::OSMESA)

# The simulator's ray caster as a compute shader, in a target of its own so that
# flue_render (and every job and the GUI) does not pull in the simulator. Only
# its test uses it so far: `flue simulate` renders on the CPU, faster on
# llvmpipe (gl_ray_caster.h).
add_library(flue_render_simulator gl_ray_caster.cc)
target_link_libraries(flue_render_simulator PUBLIC flue_render flue_simulation PRIVATE flue_warnings)
