# Runs the real flue binary: exit codes, messages, JSON.
flue_test(flue_cli_tests cli_test.cc landing_cli_test.cc cli_mission_test.cc INTEGRATION "*")
target_link_libraries(flue_cli_tests PRIVATE flue_pipeline nlohmann_json::nlohmann_json)
target_compile_definitions(flue_cli_tests PRIVATE FLUE_BINARY="$<TARGET_FILE:flue>"
  FLUE_TSP_DATA="${PROJECT_SOURCE_DIR}/tests/planning/data"
  FLUE_VEHICLE="${PROJECT_SOURCE_DIR}/resources/vehicles/inspection_quad.yaml")
add_dependencies(flue_cli_tests flue)

# Issue 28's bad inputs against the real binary: exit 2, the file named, nothing written.
flue_test(flue_cli_bad_input_tests cli_bad_input_test.cc INTEGRATION "*")
target_link_libraries(flue_cli_bad_input_tests PRIVATE nlohmann_json::nlohmann_json SQLite::SQLite3)
target_compile_definitions(flue_cli_bad_input_tests PRIVATE FLUE_BINARY="$<TARGET_FILE:flue>"
  FLUE_TSP_DATA="${PROJECT_SOURCE_DIR}/tests/planning/data")
add_dependencies(flue_cli_bad_input_tests flue)

# The review GUI's logic without a display.
flue_test(flue_review_tests review_model_test.cc review_script_test.cc)
target_link_libraries(flue_review_tests PRIVATE flue_review nlohmann_json::nlohmann_json)

# flue-review itself under Xvfb: scripted sessions, screenshots, bad input.
flue_test(flue_review_gui_tests review_gui_test.cc INTEGRATION "*")
target_link_libraries(flue_review_gui_tests PRIVATE flue_review nlohmann_json::nlohmann_json)
target_compile_definitions(flue_review_gui_tests PRIVATE FLUE_BINARY="$<TARGET_FILE:flue>"
  FLUE_REVIEW_BINARY="$<TARGET_FILE:flue-review>"
  FLUE_FAKE_VEHICLE="${PROJECT_SOURCE_DIR}/tests/app/vehicle/fake_vehicle.mjs")
add_dependencies(flue_review_gui_tests flue flue-review)

# flue report: the web report opened in headless Chromium (its self-test in the
# page), the PDF through poppler, and projects that lack something. The
# screenshot stays in the build folder as the test's artefact.
flue_test(flue_report_tests report_test.cc INTEGRATION "*")
target_link_libraries(flue_report_tests PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(flue_report_tests PRIVATE FLUE_BINARY="$<TARGET_FILE:flue>"
  FLUE_TEST_ARTEFACTS="${CMAKE_CURRENT_BINARY_DIR}/artefacts")
add_dependencies(flue_report_tests flue)
