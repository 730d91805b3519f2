# flue fuse: the smoother and baselines on simulated flights, the job's files and
# bad input, the command's exit codes (runs the flue binary: integration).
flue_test(flue_fusion_tests fusion_test.cc fuse_job_test.cc INTEGRATION "FuseJob.CommandExitCodes")
target_link_libraries(flue_fusion_tests PRIVATE flue_fusion flue_pipeline nlohmann_json::nlohmann_json)
target_compile_definitions(flue_fusion_tests PRIVATE FLUE_BINARY="$<TARGET_FILE:flue>")
add_dependencies(flue_fusion_tests flue)
