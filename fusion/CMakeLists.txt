# flue_fusion: pose sources and the IMU into one trajectory (flue fuse): the batch
# smoother (Ceres), the error-state Kalman filter and the averaging baselines, the
# plot. Uses flue_io and flue_reconstruction's IMU preintegration and factor.
find_package(Ceres REQUIRED)
add_library(flue_fusion
  accuracy.cc
  fusion.cc
  imu_carry.cc
  kalman_filter.cc
  plot.cc
  pose_average.cc
  pose_source.cc
  smoother.cc
)
target_include_directories(flue_fusion PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_fusion PUBLIC flue_io flue_reconstruction Ceres::ceres
  PRIVATE flue_warnings opencv_core opencv_imgproc opencv_imgcodecs)
