flue_test(flue_simulation_tests simulation_test.cc chimney_presets_test.cc pose_sources_test.cc
  floor_scene_test.cc)
target_link_libraries(flue_simulation_tests PRIVATE flue_simulation opencv_calib3d opencv_imgproc
                                                    nlohmann_json::nlohmann_json)
