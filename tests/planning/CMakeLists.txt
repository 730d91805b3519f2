flue_test(flue_planning_tests tsp_test.cc coverage_test.cc mission_test.cc reinspection_test.cc
  landing_spot_test.cc clearance_test.cc)
target_link_libraries(flue_planning_tests PRIVATE flue_planning)
target_compile_definitions(flue_planning_tests PRIVATE
  FLUE_TSP_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(flue_planning_tests PRIVATE nlohmann_json::nlohmann_json)
