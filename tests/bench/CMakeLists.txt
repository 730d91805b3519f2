# Benchmarks: run on demand (not by ctest); each prints a ratio against a peer
# measured in the same run.
find_package(benchmark REQUIRED)
add_executable(flue_bench_check check_bench.cc)
target_include_directories(flue_bench_check PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_check PRIVATE flue_warnings flue_io flue_simulation benchmark::benchmark
                                               opencv_imgcodecs)

add_executable(flue_bench_simulate simulate_bench.cc)
target_include_directories(flue_bench_simulate PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_simulate PRIVATE flue_warnings flue_simulation opencv_imgcodecs)

add_executable(flue_bench_tsp tsp_bench.cc)
target_include_directories(flue_bench_tsp PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_tsp PRIVATE flue_warnings flue_planning)

add_executable(flue_bench_upload upload_bench.cc)
target_include_directories(flue_bench_upload PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_upload PRIVATE flue_warnings flue_io flue_test_support)
target_compile_definitions(flue_bench_upload PRIVATE
  FLUE_FAKE_VEHICLE="${PROJECT_SOURCE_DIR}/tests/app/vehicle/fake_vehicle.mjs")

add_executable(flue_bench_devignette devignette_bench.cc)
target_include_directories(flue_bench_devignette PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_devignette PRIVATE flue_warnings flue_reconstruction flue_pipeline flue_simulation)

add_executable(flue_bench_unwrap unwrap_bench.cc)
target_include_directories(flue_bench_unwrap PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_unwrap PRIVATE flue_warnings flue_pipeline flue_simulation)

# pcl::Poisson, the peer of the default mesher; PCL headers in this one file only.
# Debian's VTK (which PCL's config loads) names MPI::MPI_C without finding it.
enable_language(C)  # FindMPI finds MPI_C only with C enabled
find_package(MPI COMPONENTS C)
find_package(PCL REQUIRED COMPONENTS common features search kdtree surface)
add_executable(flue_bench_mesh mesh_bench.cc)
target_include_directories(flue_bench_mesh PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(flue_bench_mesh SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(flue_bench_mesh PRIVATE flue_warnings flue_reconstruction flue_simulation
  ${PCL_LIBRARIES})

add_executable(flue_bench_review review_bench.cc)
target_include_directories(flue_bench_review PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_review PRIVATE flue_warnings flue_io nlohmann_json::nlohmann_json
  opencv_imgcodecs opencv_imgproc)
target_compile_definitions(flue_bench_review PRIVATE FLUE_REVIEW_BINARY="$<TARGET_FILE:flue-review>")
add_dependencies(flue_bench_review flue-review)

add_executable(flue_bench_fast fast_bench.cc)
target_include_directories(flue_bench_fast PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_fast PRIVATE flue_warnings flue_pipeline flue_reconstruction flue_simulation
  opencv_imgcodecs)

# flue import on a generated MCAP, beside cp of the same file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
add_library(flue_bench_ros1_writer OBJECT ros1_bench_writer.cc)  # C++17, as ROS 1's headers
set_target_properties(flue_bench_ros1_writer PROPERTIES CXX_STANDARD 17)
target_include_directories(flue_bench_ros1_writer PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_ros1_writer PRIVATE flue_ros1_sdk opencv_core)
add_executable(flue_bench_import import_bench.cc ../import/mcap_test_writer.cc
  ../import/cdr_test_writer.cc $<TARGET_OBJECTS:flue_bench_ros1_writer>)
target_include_directories(flue_bench_import PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_import PRIVATE flue_warnings flue_pipeline PkgConfig::ZSTD
  PkgConfig::LZ4 opencv_core opencv_imgproc flue_ros1_sdk)
add_executable(flue_bench_preintegration preintegration_bench.cc)
target_include_directories(flue_bench_preintegration PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_preintegration PRIVATE flue_warnings flue_reconstruction)

add_executable(flue_bench_fuse fuse_bench.cc)
target_include_directories(flue_bench_fuse PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_fuse PRIVATE flue_warnings flue_fusion flue_test_support)

add_executable(flue_bench_report report_bench.cc)
target_include_directories(flue_bench_report PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_report PRIVATE flue_warnings flue_io nlohmann_json::nlohmann_json)
target_compile_definitions(flue_bench_report PRIVATE FLUE_BINARY="$<TARGET_FILE:flue>")
add_dependencies(flue_bench_report flue)
add_executable(flue_bench_landing landing_bench.cc)
target_include_directories(flue_bench_landing PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_landing PRIVATE flue_warnings flue_planning flue_simulation)
# The down camera's depth filter and elevation map; OpenCV's StereoBM/SGBM and rgbd's
# depthTo3d as peers.
add_executable(flue_bench_elevation elevation_bench.cc)
target_include_directories(flue_bench_elevation PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_elevation PRIVATE flue_warnings flue_reconstruction flue_simulation
  opencv_calib3d opencv_rgbd)
add_executable(flue_bench_suggest suggest_bench.cc)
target_include_directories(flue_bench_suggest PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_suggest PRIVATE flue_warnings flue_pipeline opencv_core)

# flue's mesher against COLMAP's poisson_mesher on a dense workspace's points.
add_executable(flue_bench_dense_mesh dense_mesh_bench.cc)
target_include_directories(flue_bench_dense_mesh PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_bench_dense_mesh PRIVATE flue_warnings flue_pipeline flue_test_support
  nlohmann_json::nlohmann_json)
