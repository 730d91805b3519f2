flue_test(flue_reconstruction_tests vignetting_test.cc axis_fit_test.cc unwrap_test.cc
  deviation_test.cc stereo_features_test.cc fast_map_test.cc bundle_adjustment_test.cc reprojection_cost_test.cc ../io/flight_fixture.cc ../io/wall_truth.cc
  ../io/defect_contrast.cc)
target_link_libraries(flue_reconstruction_tests PRIVATE flue_reconstruction flue_simulation flue_jobs)
