# `flue import` of bags written by independent writers: MCAP by @mcap/core
# (write_mcap.mjs), ROS 1 bags by Debian's rosbag (write_ros1_bag.py), rosbag2
# .db3 by Python's sqlite3 (write_db3.py). The writers' packages come from
# scripts/setup.sh; without them, or while flue does not read a format, the
# tests are skipped, not failed.
flue_test(flue_import_writers_tests
  independent_import.cc
  mcap_writers_test.cc
  ros1_writers_test.cc
  db3_writers_test.cc
  INTEGRATION "*"  # the flue binary and the writers
)
target_link_libraries(flue_import_writers_tests PRIVATE nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(flue_import_writers_tests PRIVATE FLUE_BINARY="$<TARGET_FILE:flue>"
  FLUE_WRITERS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(flue_import_writers_tests flue)
