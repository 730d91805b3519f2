include(GoogleTest)

# One test executable per area, mirroring the source folders.
function(flue_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE flue_warnings flue_io flue_simulation GTest::gtest_main
                                        opencv_imgcodecs opencv_imgproc)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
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
