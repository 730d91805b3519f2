# flue_planning: coverage spirals, inspection poses, TSP, landing spots, missions.
# No sources yet; it may use flue_io only (ARCHITECTURE.md).
add_library(flue_planning INTERFACE)
target_link_libraries(flue_planning INTERFACE flue_io)
