configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/app/version.h @ONLY)

# The review GUI's logic without GL: viewport, tiles, source images, the
# --script language.
add_library(flue_review review/review_model.cc review/review_session.cc review/script.cc
  review/suggest_runner.cc)
target_include_directories(flue_review PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_review PUBLIC flue_io flue_pipeline flue_reconstruction flue_planning
  PRIVATE flue_warnings flue_vtk nlohmann_json::nlohmann_json)

# The command-line layer: options in, library call, exit code out.
add_executable(flue
  main.cc
  cli_check.cc
  cli_fast.cc
  cli_fuse.cc
  cli_devignette.cc
  cli_simulate.cc
  cli_plan.cc
  cli_mission.cc
  cli_unwrap.cc
  cli_dense.cc
  cli_import.cc
  cli_tags.cc
  cli_landing.cc
  cli_elevation.cc
  cli_jobs.cc
  cli_project.cc
  cli_report.cc
  cli_suggest.cc
  cli_values.cc
  console_progress.cc
)
target_include_directories(flue PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(flue PRIVATE flue_warnings flue_io flue_simulation flue_planning flue_pipeline flue_review CLI11::CLI11 spdlog::spdlog
                                   nlohmann_json::nlohmann_json)
install(TARGETS flue RUNTIME DESTINATION bin)

# The review GUI: GLFW (window, input) + Dear ImGui (Debian's libimgui-dev and
# its GLFW backend); GL through flue_render's loader, so that the same GUI also
# renders headless on OSMesa (--offscreen).
find_package(PkgConfig REQUIRED)
find_package(glfw3 3.3 REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
add_executable(flue-review review/main.cc review/review_app.cc review/review_app_script.cc
  review/wall_overlay.cc review/mission_panel.cc review/tile_cache.cc review/platform.cc
  review/review_scene.cc review/gui_renderer.cc)
target_link_libraries(flue-review PRIVATE flue_warnings flue_review flue_pipeline flue_planning flue_render PkgConfig::IMGUI glfw
  CLI11::CLI11 opencv_imgcodecs opencv_imgproc)
install(TARGETS flue-review RUNTIME DESTINATION bin)
