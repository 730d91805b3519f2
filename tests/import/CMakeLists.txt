# The MCAP reader, the CDR decoder and the import job, on MCAP files written in
# the tests by a writer independent of the reader (mcap_test_writer.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
# The ROS 1 bag writer of the tests: rosbag_storage's own, C++17 like the
# generated message headers it includes.
add_library(flue_ros1_test_writer OBJECT ros1_test_writer.cc)
set_target_properties(flue_ros1_test_writer PROPERTIES CXX_STANDARD 17)
target_include_directories(flue_ros1_test_writer PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_ros1_test_writer PRIVATE flue_ros1_sdk opencv_core opencv_imgproc
                      opencv_imgcodecs)
find_package(SQLite3 REQUIRED)
flue_test(flue_import_tests
  mcap_test_writer.cc
  cdr_test_writer.cc
  mcap_reader_test.cc
  cdr_test.cc
  import_flight.cc
  import_job_test.cc
  import_cli_test.cc
  bag_import_test.cc
  $<TARGET_OBJECTS:flue_ros1_test_writer>
  INTEGRATION "ImportCli.*"  # the flue binary
)
target_link_libraries(flue_import_tests PRIVATE flue_import flue_pipeline PkgConfig::ZSTD PkgConfig::LZ4)
target_link_libraries(flue_import_tests PRIVATE nlohmann_json::nlohmann_json flue_ros1_sdk
                      SQLite::SQLite3)
target_compile_definitions(flue_import_tests PRIVATE FLUE_BINARY="$<TARGET_FILE:flue>")
add_dependencies(flue_import_tests flue)

add_subdirectory(writers)
