flue_test(flue_io_tests
  camera_test.cc
  stereo_rig_test.cc
  trajectory_test.cc
  text_lines_test.cc
  pose_file_test.cc
  kalibr_test.cc
  image_header_test.cc
  mesh_test.cc
  mesh_fuzz_findings_test.cc
  mavlink_test.cc
  mission_upload_test.cc
  tiled_tiff_test.cc
  project_suggestions_test.cc
  deep_zoom_test.cc
  wall_file_test.cc
  colmap_model_test.cc
  subprocess_test.cc
  project_db_test.cc
  flight_check_test.cc
  imu_test.cc
  dataset_ground_truth_test.cc
  INTEGRATION "MissionUpload.*"  # the node-mavlink vehicle
)
target_link_libraries(flue_io_tests PRIVATE opencv_calib3d yaml-cpp)
target_link_libraries(flue_io_tests PRIVATE nlohmann_json::nlohmann_json TIFF::TIFF)
target_compile_definitions(flue_io_tests PRIVATE
  FLUE_FAKE_VEHICLE="${PROJECT_SOURCE_DIR}/tests/app/vehicle/fake_vehicle.mjs")
