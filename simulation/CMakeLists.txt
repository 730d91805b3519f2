# flue_simulation: synthetic flights with ground truth (CPU ray caster over an
# analytic chimney model). Uses flue_io only.

# The presets, resources/presets/*.yaml, embedded at build time so that the installed binary
# reads no preset file (STYLE.md rule 9). Listed, not globbed: PresetNames() gives the chimneys
# in this order.
set(FLUE_PRESETS
  ${PROJECT_SOURCE_DIR}/resources/presets/chimney_mockup.yaml
  ${PROJECT_SOURCE_DIR}/resources/presets/chimney_industrial.yaml
  ${PROJECT_SOURCE_DIR}/resources/presets/chimney_white.yaml
)
string(REPLACE ";" "|" FLUE_PRESET_LIST "${FLUE_PRESETS}")
set(FLUE_PRESETS_CC ${CMAKE_CURRENT_BINARY_DIR}/embedded_presets.cc)
add_custom_command(
  OUTPUT ${FLUE_PRESETS_CC}
  COMMAND ${CMAKE_COMMAND} "-DINPUTS=${FLUE_PRESET_LIST}" -DOUTPUT=${FLUE_PRESETS_CC}
          -DHEADER=simulation/embedded_presets.h -DNAMESPACE=flue::sim -DFUNCTION=EmbeddedPreset
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_resources.cmake
  DEPENDS ${FLUE_PRESETS} ${PROJECT_SOURCE_DIR}/cmake/embed_resources.cmake
  COMMENT "Embedding resources/presets/"
  VERBATIM)

add_library(flue_simulation
  chimney.cc
  chimney_base_shape.cc
  chimney_defects.cc
  chimney_intersect.cc
  chimney_presets.cc
  chimney_surface.cc
  flight_path.cc
  floor_flight.cc
  floor_scene.cc
  floor_scene_renderer.cc
  floor_tags.cc
  ground_truth.cc
  imu.cc
  pose_sources.cc
  preset_fields.cc
  renderer.cc
  rig.cc
  simulator.cc
  ${FLUE_PRESETS_CC}
)
target_include_directories(flue_simulation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_simulation
  PUBLIC flue_io
  PRIVATE flue_warnings opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json yaml-cpp
          apriltag::apriltag apriltag::apriltag-utils)
# The ray caster's batch loops (Chimney::BaseExits) and the sensor's rows select instead
# of branching; GCC vectorises such loops only when it may assume floating-point
# operations do not trap and sqrt need not set errno (nothing here enables FP exceptions
# or reads errno). Values are unchanged.
target_compile_options(flue_simulation PRIVATE -fno-trapping-math -fno-math-errno)

# The ray caster floors coordinates several times a pixel. SSE4.1 (every x86-64
# CPU since 2008-2011) does it in one instruction, which makes the renderer
# about a quarter faster; baseline x86-64 needs an exact trick instead
# (simulation/noise.h). Built for it only when this machine runs it, since the
# setup script builds where flue runs; the images are the same either way.
include(CheckCXXSourceRuns)
set(CMAKE_REQUIRED_FLAGS -msse4.1)
check_cxx_source_runs([[
#include <smmintrin.h>
int main() {
  volatile double x = -2.5;
  return _mm_cvtsd_f64(_mm_floor_sd(_mm_setzero_pd(), _mm_set_sd(x))) == -3.0 ? 0 : 1;
}]] FLUE_SIMULATION_SSE41)
unset(CMAKE_REQUIRED_FLAGS)
if(FLUE_SIMULATION_SSE41)
  target_compile_options(flue_simulation PRIVATE -msse4.1)
endif()
