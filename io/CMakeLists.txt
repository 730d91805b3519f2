add_library(flue_io
  obj_mesh.cc
  calibration.cc
  chimney_geometry.cc
  geodesy.cc
  camera.cc
  colmap_model.cc
  colmap_binary.cc
  colmap_database.cc
  dataset.cc
  deep_zoom.cc
  elevation_grid.cc
  defects_file.cc
  flight_check.cc
  frame_index.cc
  image_header.cc
  imu.cc
  imu_check.cc
  json_file.cc
  kalibr.cc
  mavlink.cc
  mavlink_signing.cc
  mesh.cc
  mesh_file.cc
  mission.cc
  mission_upload.cc
  pose_file.cc
  problem.cc
  project_db.cc
  project_suggestions.cc
  progress.cc
  rigid.cc
  stereo_rig.cc
  subprocess.cc
  text_lines.cc
  tiled_tiff.cc
  tiled_tiff_reader.cc
  trajectory.cc
  vehicle_profile.cc
  wall_file.cc
  yaml_fields.cc
)
target_include_directories(flue_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_io
  PUBLIC Eigen3::Eigen opencv_core nlohmann_json::nlohmann_json
  PRIVATE flue_warnings opencv_imgcodecs opencv_imgproc yaml-cpp nlohmann_json::nlohmann_json TIFF::TIFF
          Threads::Threads SQLite::SQLite3 tinyobjloader::tinyobjloader OpenSSL::Crypto)
