# The MCAP reader, the CDR decoder and the import job, on MCAP files written in
# the tests by a writer independent of the reader (mcap_test_writer.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
flue_test(flue_import_tests
  mcap_test_writer.cc
  cdr_test_writer.cc
  mcap_reader_test.cc
  cdr_test.cc
  import_flight.cc
  import_job_test.cc
  import_cli_test.cc
  INTEGRATION "ImportCli.*"  # the flue binary
)
target_link_libraries(flue_import_tests PRIVATE flue_import flue_pipeline PkgConfig::ZSTD PkgConfig::LZ4)
target_link_libraries(flue_import_tests PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(flue_import_tests PRIVATE FLUE_BINARY="$<TARGET_FILE:flue>")
add_dependencies(flue_import_tests flue)

add_subdirectory(writers)
