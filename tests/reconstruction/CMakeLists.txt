flue_test(flue_reconstruction_tests vignetting_test.cc axis_fit_test.cc unwrap_test.cc
  deviation_test.cc stereo_features_test.cc fast_map_test.cc bundle_adjustment_test.cc reprojection_cost_test.cc
  imu_preintegration_test.cc imu_factor_test.cc simulated_imu_test.cc stereo_inertial_tracking_test.cc
  defect_suggestions_test.cc
  INTEGRATION "FastMap.BundleAdjustmentBeatsTheOnboardEstimateOnTheMockup:StereoFeatures.*:StereoInertial.Mockup*:StereoInertial.Industrial*:StereoInertial.FastRotation*:StereoInertial.StereoAlone*")
target_link_libraries(flue_reconstruction_tests PRIVATE flue_reconstruction flue_simulation flue_pipeline)

# The AprilTag floor map: detection on rendered floors (unit), the map and poses on
# simulated flights with the down camera (integration).
flue_test(flue_tags_tests tag_detection_test.cc tag_map_test.cc INTEGRATION "TagMap.*")
target_link_libraries(flue_tags_tests PRIVATE flue_reconstruction flue_simulation flue_pipeline
                                              nlohmann_json::nlohmann_json)
