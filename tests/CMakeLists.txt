include(GoogleTest)

# One test executable per area, mirroring the source folders. Tests carry the
# label "unit" or "integration" (`ctest -L unit`, `ctest -LE integration`: the
# unit tests in under two minutes). INTEGRATION names a gtest filter of the
# tests that run whole flights, real COLMAP or the binaries ("*": all of them).
# SERIAL names a filter of integration tests that use every core for minutes:
# they run alone (beside another test they doubled their time), the rest two
# at a time.
function(flue_test name)
  cmake_parse_arguments(FLUE_TEST "" "SERIAL;INTEGRATION" "" ${ARGN})
  add_executable(${name} ${FLUE_TEST_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE flue_warnings flue_io flue_simulation flue_test_support
                                        GTest::gtest_main opencv_imgcodecs opencv_imgproc)
  set(integration "${FLUE_TEST_INTEGRATION}")
  set(serial "${FLUE_TEST_SERIAL}")
  set(not_unit "${integration}")
  if(serial)
    list(APPEND not_unit "${serial}")
  endif()
  list(JOIN not_unit ":" not_unit)
  if(NOT integration STREQUAL "*")
    if(not_unit)
      set(unit_filter "*-${not_unit}")
    else()
      set(unit_filter "*")
    endif()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${unit_filter}"
                         TEST_LIST ${name}_unit PROPERTIES TIMEOUT 300 LABELS unit)
  endif()
  if(integration)
    set(filter "${integration}")
    if(serial)
      set(filter "${filter}-${serial}")
    endif()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${filter}"
                         TEST_LIST ${name}_integration PROPERTIES TIMEOUT 300 LABELS integration)
  endif()
  if(serial)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${serial}"
                         TEST_LIST ${name}_serial
                         PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS integration)
  endif()
endfunction()

# Helpers the test areas share: simulated flights, the simulator's wall truth,
# defect contrast on a wall image, the node-mavlink fake vehicle.
add_library(flue_test_support STATIC support/flight_fixture.cc support/wall_truth.cc
  support/defect_contrast.cc support/defect_match.cc support/fake_vehicle.cc support/sensor_flight.cc)
target_include_directories(flue_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_test_support PUBLIC flue_io flue_simulation flue_reconstruction
  PRIVATE flue_warnings opencv_imgcodecs opencv_imgproc GTest::gtest)
target_compile_definitions(flue_test_support PRIVATE
  FLUE_FAKE_VEHICLE="${PROJECT_SOURCE_DIR}/tests/app/vehicle/fake_vehicle.mjs")

# The issue-27 evaluation tool (suggestions on a wall against the simulator's truth).
add_executable(flue_suggest_eval tools/suggest_eval.cc)
target_link_libraries(flue_suggest_eval PRIVATE flue_warnings flue_test_support flue_pipeline)
# The issue-26 evaluation tool (a `flue fast` output against the simulator's truth).
add_executable(flue_fast_eval tools/fast_eval.cc)
target_link_libraries(flue_fast_eval PRIVATE flue_warnings flue_test_support flue_reconstruction
  nlohmann_json::nlohmann_json)

add_subdirectory(io)
add_subdirectory(import)
add_subdirectory(pipeline)
add_subdirectory(app)
add_subdirectory(simulation)
add_subdirectory(planning)
add_subdirectory(reconstruction)
add_subdirectory(fusion)
if(FLUE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
add_subdirectory(render)
add_subdirectory(vtk)
# The fuzz harnesses replayed on their committed corpora (FuzzReplay.NAME).
add_subdirectory(fuzz)
