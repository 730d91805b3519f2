# libFuzzer harnesses (FLUE_FUZZ=ON, clang; scripts/fuzz.sh builds and runs
# them). Each reads its seeds from corpus/NAME, which stays as committed: what
# a run finds goes to the build folder's corpus/NAME, a crash to artifacts/NAME.
# `ctest -L fuzz` runs each for FLUE_FUZZ_SECONDS.
set(FLUE_FUZZ_SECONDS 10 CACHE STRING "Seconds each harness runs under ctest -L fuzz")

function(flue_fuzzer name)
  add_executable(${name}_fuzzer ${name}_fuzzer.cc ${ARGN})
  target_include_directories(${name}_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name}_fuzzer PRIVATE flue_warnings flue_io flue_planning)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  set(found ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  set(artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}/)
  file(MAKE_DIRECTORY ${found} ${artifacts})
  add_test(NAME fuzz_${name}
           COMMAND ${name}_fuzzer -max_total_time=${FLUE_FUZZ_SECONDS} -rss_limit_mb=2048
                   -timeout=10 -print_final_stats=1 -artifact_prefix=${artifacts}
                   ${found} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  math(EXPR limit "${FLUE_FUZZ_SECONDS} + 60")
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT ${limit})
endfunction()

flue_fuzzer(flight)
flue_fuzzer(png_header)
flue_fuzzer(ply)
flue_fuzzer(obj)
flue_fuzzer(tsplib)
flue_fuzzer(defects)
flue_fuzzer(mavlink)
flue_fuzzer(mission)
flue_fuzzer(review_script ${PROJECT_SOURCE_DIR}/app/review/script.cc)
