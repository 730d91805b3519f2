# flue_reconstruction: sfm, vignetting, surface, dense, unwrap (ARCHITECTURE.md).
# It holds no sources yet; the target exists so that its dependencies are found
# (and the setup script proven) before the first algorithm lands.
find_package(Ceres REQUIRED)
find_package(OpenMesh REQUIRED)
add_library(flue_reconstruction INTERFACE)
target_link_libraries(flue_reconstruction INTERFACE flue_io Ceres::ceres)
