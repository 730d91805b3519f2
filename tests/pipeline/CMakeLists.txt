# The jobs on simulated ground truth (library level, OSMesa; real COLMAP).
flue_test(flue_pipeline_tests wall_orthoimage_test.cc devignette_test.cc dense_job_test.cc
  report_pyramid_test.cc
  suggest_test.cc
  INTEGRATION "DenseJob.*:DevignetteFlight.*:SuggestDefects.FindsTheTrueDefects*:WallOrthoimage.GroundTruthDefectsStandOutOnTheMockup:WallOrthoimage.DefectsAppearWhereTheGroundTruthPutsThem"
  SERIAL "DenseJob.ColmapWithKnownPosesThenCpuStereoMeetsTheMockupTruth")
target_link_libraries(flue_pipeline_tests PRIVATE flue_pipeline flue_vtk nlohmann_json::nlohmann_json)
target_compile_definitions(flue_pipeline_tests PRIVATE FLUE_BINARY="$<TARGET_FILE:flue>")
add_dependencies(flue_pipeline_tests flue)

