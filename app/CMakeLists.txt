add_subdirectory(render)

configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/app/version.h @ONLY)

# The command-line layer: options in, library call, exit code out.
add_executable(flue
  main.cc
  cli_check.cc
  cli_simulate.cc
  cli_plan.cc
  cli_mission.cc
  console_progress.cc
)
target_include_directories(flue PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(flue PRIVATE flue_warnings flue_io flue_simulation flue_planning flue_render CLI11::CLI11 spdlog::spdlog
                                   nlohmann_json::nlohmann_json)
install(TARGETS flue RUNTIME DESTINATION bin)
