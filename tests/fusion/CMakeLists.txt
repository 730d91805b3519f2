# flue fuse: the smoother and baselines on simulated flights, bad input, the CLI.
flue_test(flue_fusion_tests fusion_test.cc)
target_link_libraries(flue_fusion_tests PRIVATE flue_fusion)
