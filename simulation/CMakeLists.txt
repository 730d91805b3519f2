# flue_simulation: synthetic flights with ground truth (CPU ray caster over an
# analytic chimney model). Uses flue_io only.
add_library(flue_simulation
  chimney.cc
  flight_path.cc
  ground_truth.cc
  renderer.cc
  rig.cc
  simulator.cc
)
target_include_directories(flue_simulation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_simulation
  PUBLIC flue_io
  PRIVATE flue_warnings opencv_imgcodecs nlohmann_json::nlohmann_json)
