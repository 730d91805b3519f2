cmake_minimum_required(VERSION 3.25)

project(flue VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(FLUE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLUE_BUILD_BENCHMARKS "Build tests/bench (run on demand, not by ctest)" ON)
# ASan + UBSan over everything flue compiles (scripts/setup.sh test --sanitize:
# build-asan, the unit tests run there). Undefined behaviour stops the program.
option(FLUE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(FLUE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings apply to flue's own targets only, never to third-party headers.
add_library(flue_warnings INTERFACE)
target_compile_options(flue_warnings INTERFACE -Wall -Wextra -Wpedantic)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d video)
find_package(yaml-cpp REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(TIFF REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)  # libssl-dev: SHA-256 of MAVLink 2 signing
find_package(tinyobjloader REQUIRED)  # libtinyobjloader-dev
find_package(apriltag REQUIRED)  # libapriltag-dev: floor tags (simulation), flue tags

# Fuzzing: only the libraries the libFuzzer harnesses read with (flue_io,
# flue_planning, the review script parser) and the harnesses (tests/fuzz),
# instrumented with ASan and UBSan, in a build folder of its own
# (scripts/fuzz.sh: build-fuzz).
option(FLUE_FUZZ "Build the libFuzzer harnesses alone (clang++, ASan + UBSan)" OFF)
if(FLUE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FLUE_FUZZ=ON needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # -O1 and line tables: fast enough to fuzz, quick to build, stacks with lines;
  # asserts stay on (they are invariants the fuzzer should trip).
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -gline-tables-only")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  enable_testing()
  add_subdirectory(io)
  add_subdirectory(planning)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(io)
add_subdirectory(vtk)
add_subdirectory(reconstruction)
add_subdirectory(fusion)
add_subdirectory(planning)
add_subdirectory(simulation)
add_subdirectory(render)
add_subdirectory(import)
add_subdirectory(pipeline)
add_subdirectory(app)

# Presets and other small assets (ARCHITECTURE.md), for users to read and copy: flue itself
# reads the copies embedded at build time.
install(DIRECTORY resources/ DESTINATION share/flue)

if(FLUE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
