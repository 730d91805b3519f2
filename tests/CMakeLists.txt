include(GoogleTest)

# One test executable per area, mirroring the source folders. SERIAL names a
# gtest filter of tests that use every core for minutes: they run alone (beside
# another test they doubled their time), the rest two at a time.
function(flue_test name)
  cmake_parse_arguments(FLUE_TEST "" "SERIAL" "" ${ARGN})
  add_executable(${name} ${FLUE_TEST_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE flue_warnings flue_io flue_simulation GTest::gtest_main
                                        opencv_imgcodecs opencv_imgproc)
  if(FLUE_TEST_SERIAL)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${FLUE_TEST_SERIAL}"
                         PROPERTIES TIMEOUT 300)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${FLUE_TEST_SERIAL}"
                         PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endfunction()

add_subdirectory(io)
add_subdirectory(app)
add_subdirectory(simulation)
add_subdirectory(planning)
add_subdirectory(reconstruction)
if(FLUE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
add_subdirectory(render)
