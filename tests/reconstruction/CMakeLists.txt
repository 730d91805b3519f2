flue_test(flue_reconstruction_tests vignetting_test.cc axis_fit_test.cc unwrap_test.cc
  deviation_test.cc stereo_features_test.cc fast_map_test.cc bundle_adjustment_test.cc reprojection_cost_test.cc
  imu_preintegration_test.cc imu_factor_test.cc simulated_imu_test.cc stereo_inertial_tracking_test.cc
  defect_suggestions_test.cc texture_test.cc wall_surface_fit_test.cc
  INTEGRATION "FastMap.BundleAdjustmentBeatsTheOnboardEstimateOnTheMockup:StereoFeatures.*:StereoInertial.Mockup*:StereoInertial.Industrial*:StereoInertial.FastRotation*:StereoInertial.StereoAlone*")
target_link_libraries(flue_reconstruction_tests PRIVATE flue_reconstruction flue_simulation flue_pipeline)

# The AprilTag floor map: detection on rendered floors (unit), the map and poses on
# simulated flights with the down camera (integration).
flue_test(flue_tags_tests tag_detection_test.cc tag_map_test.cc INTEGRATION "TagMap.*")
target_link_libraries(flue_tags_tests PRIVATE flue_reconstruction flue_simulation flue_pipeline
                                              nlohmann_json::nlohmann_json)

# The down camera's depth filter and elevation maps (issue 25), against the floors' truth.
flue_test(flue_elevation_tests depth_filter_test.cc elevation_map_test.cc elevation_job_test.cc
  occupancy_octree_test.cc
  INTEGRATION "ElevationMapping.*:DepthFilter.ConvergedDepthsOnTheLandingFloorsAt2m:ElevationJob.FloorFlight*")
target_link_libraries(flue_elevation_tests PRIVATE flue_reconstruction flue_simulation flue_pipeline)
