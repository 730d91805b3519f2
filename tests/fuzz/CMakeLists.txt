# The libFuzzer harnesses, built two ways.
#
# FLUE_FUZZ=ON (clang, scripts/fuzz.sh: build-fuzz): NAME_fuzzer, the real
# fuzzers. Each reads its seeds from corpus/NAME, which stays as committed: what
# a run finds goes to the build folder's corpus/NAME, a crash to artifacts/NAME.
# `ctest -L fuzz` runs each for FLUE_FUZZ_SECONDS.
#
# FLUE_FUZZ=OFF (the normal build, tests/CMakeLists.txt): NAME_replay, the
# same harness linked with replay_main.cc instead of libFuzzer, run by ctest as
# the unit test FuzzReplay.NAME on every input of corpus/NAME (the seeds and
# what past runs found that raised coverage): seconds, no clang build.
if(FLUE_FUZZ)
  set(FLUE_FUZZ_SECONDS 10 CACHE STRING "Seconds each harness runs under ctest -L fuzz")
endif()

if(NOT FLUE_FUZZ)
  # main() compiled once for all replays.
  add_library(flue_fuzz_replay_main OBJECT replay_main.cc)
  target_link_libraries(flue_fuzz_replay_main PRIVATE flue_warnings)
  # All replays, for builds of a target list (setup.sh test --sanitize).
  add_custom_target(flue_fuzz_replays)
endif()

function(flue_fuzzer name)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(FLUE_FUZZ)
    set(exe ${name}_fuzzer)
    add_executable(${exe} ${name}_fuzzer.cc ${ARGN})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe ${name}_replay)
    add_executable(${exe} ${name}_fuzzer.cc $<TARGET_OBJECTS:flue_fuzz_replay_main> ${ARGN})
  endif()
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${exe} PRIVATE flue_warnings flue_io flue_planning)
  if(NOT FLUE_FUZZ)
    add_test(NAME FuzzReplay.${name} COMMAND ${exe} ${corpus})
    add_dependencies(flue_fuzz_replays ${exe})
    set_tests_properties(FuzzReplay.${name} PROPERTIES LABELS unit TIMEOUT 60)
    return()
  endif()
  set(found ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  set(artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}/)
  file(MAKE_DIRECTORY ${found} ${artifacts})
  add_test(NAME fuzz_${name}
           COMMAND ${exe} -max_total_time=${FLUE_FUZZ_SECONDS} -rss_limit_mb=2048
                   -timeout=10 -print_final_stats=1 -artifact_prefix=${artifacts}
                   ${found} ${corpus})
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
