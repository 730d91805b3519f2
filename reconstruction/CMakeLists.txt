# flue_reconstruction: sfm, vignetting, surface, dense, unwrap (ARCHITECTURE.md).
# So far: vignetting (thin-plate spline fit), the chimney axis (Ceres), unwrapping
# and the deviation layer (OpenMesh).
find_package(Ceres REQUIRED)
find_package(OpenMesh REQUIRED)
add_library(flue_reconstruction
  axis_fit.cc
  fast_map.cc
  height_field_mesh.cc
  imu_factor.cc
  imu_preintegration.cc
  trajectory_error.cc
  bundle_adjustment.cc
  inertial_bundle.cc
  reprojection_cost.cc
  stereo_features.cc
  tag_detection.cc
  tag_map.cc
  tag_pose.cc
  dense_fusion.cc
  depth_filter.cc
  depth_regularization.cc
  elevation_map.cc
  elevation_mapper.cc
  occupancy_octree.cc
  tracks.cc
  stereo_inertial_tracking.cc
  colour_vignetting.cc
  defect_suggestions.cc defect_cracks.cc
  deviation.cc
  texture.cc
  thin_plate_spline.cc
  unwrap.cc
  vignetting.cc
  wall_surface_fit.cc
)
target_include_directories(flue_reconstruction PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_reconstruction PUBLIC flue_io opencv_core Ceres::ceres
  PRIVATE flue_warnings OpenMeshCore nlohmann_json::nlohmann_json opencv_imgproc opencv_imgcodecs
  opencv_features2d opencv_video opencv_calib3d apriltag::apriltag)
