# flue_planning: coverage spirals, inspection poses, TSP, landing spots, missions.
# It may use flue_io only (ARCHITECTURE.md).
add_library(flue_planning
  clearance.cc
  coverage.cc
  landing_shiftbox.cc
  landing_spot.cc
  mission_builder.cc
  reinspection.cc
  tsp.cc
  tsplib.cc
)
target_include_directories(flue_planning PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_planning PUBLIC flue_io PRIVATE flue_warnings)
