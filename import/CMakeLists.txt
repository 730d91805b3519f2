# flue_import: recordings of other tools -> flue's data model (ARCHITECTURE.md).
# Kept out of flue_io so that zstd, lz4 and the ROS 1 libraries reach only what imports.
#
# Hand-written here, against published specifications: the MCAP container
# (github.com/foxglove/mcap, website/docs/spec), the XCDR1 layout of the ROS 2
# messages flue reads, and a sequential reader of ROS 1 bag records for bags
# whose index is missing (rosbag_storage reads indexed bags and decompresses
# every chunk). Debian 12 packages no C++ MCAP library (the upstream one is
# header-only and unpackaged), and a CDR decoder for a handful of fixed message
# types is smaller than a dependency on a DDS implementation. ROS 1 messages are
# decoded by the generated headers (libsensor-msgs-dev and friends).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # libzstd-dev
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)    # liblz4-dev
find_package(ZLIB REQUIRED)                                # CRC32 (zlib1g-dev)
find_package(PNG REQUIRED)                                 # frames as PNG (libpng-dev)
find_package(SQLite3 REQUIRED)                             # rosbag2 .db3 (libsqlite3-dev)

# ROS 1 (librosbag-storage-dev and the message packages). Their CMake configs
# are catkin's and run Python modules Debian's python3 has but a pyenv python
# may not, so the libraries are found directly.
foreach(lib rosbag_storage roslz4 bz2 roscpp_serialization rostime cpp_common console_bridge)
  find_library(FLUE_ROS1_${lib} ${lib} REQUIRED)
  list(APPEND flue_ros1_libraries ${FLUE_ROS1_${lib}})
endforeach()
find_path(FLUE_ROS1_BAG_INCLUDE rosbag/bag.h REQUIRED)
find_path(FLUE_PLUGINLIB_INCLUDE pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib REQUIRED)
find_path(FLUE_CLASS_LOADER_INCLUDE class_loader/class_loader.hpp PATH_SUFFIXES class_loader
          REQUIRED)
# rosbag/bag.h includes pluginlib (for its encryptor plugins), which includes
# ROS 2's class_loader, rcpputils, rcutils and ament_index_cpp: Debian installs
# each under a folder of its own name.
find_path(FLUE_RCPPUTILS_INCLUDE rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils REQUIRED)
find_path(FLUE_RCUTILS_INCLUDE rcutils/types.h PATH_SUFFIXES rcutils REQUIRED)
find_path(FLUE_AMENT_INDEX_INCLUDE ament_index_cpp/get_resource.hpp
          PATH_SUFFIXES ament_index_cpp REQUIRED)
set(flue_ros1_includes ${FLUE_ROS1_BAG_INCLUDE} ${FLUE_PLUGINLIB_INCLUDE}
    ${FLUE_CLASS_LOADER_INCLUDE} ${FLUE_RCPPUTILS_INCLUDE} ${FLUE_RCUTILS_INCLUDE}
    ${FLUE_AMENT_INDEX_INCLUDE})

# The ROS 1 headers and libraries as one target (the tests' bag writer uses it too).
add_library(flue_ros1_sdk INTERFACE)
target_include_directories(flue_ros1_sdk SYSTEM INTERFACE ${flue_ros1_includes})
target_link_libraries(flue_ros1_sdk INTERFACE ${flue_ros1_libraries})

# The generated ROS 1 message headers use std::allocator<void>::rebind (gone in
# C++20): their one translation unit is C++17, behind a C++17 header.
add_library(flue_import_ros1 OBJECT ros1_messages.cc)
set_target_properties(flue_import_ros1 PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
target_include_directories(flue_import_ros1 PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_import_ros1 PRIVATE flue_warnings flue_ros1_sdk)
# The bag reader is C++20 but sees rosbag's headers, as system headers.
add_library(flue_import_ros1_bag OBJECT ros1_bag.cc)
set_target_properties(flue_import_ros1_bag PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(flue_import_ros1_bag PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_import_ros1_bag PRIVATE flue_warnings flue_ros1_sdk)

add_library(flue_import
  camera_info.cc
  cdr_reader.cc
  decompress.cc
  image_writer.cc
  mcap_reader.cc
  mcap_summary.cc
  png_encoder.cc
  recording.cc
  rosbag2_sqlite.cc
  ros_image.cc
  ros_messages.cc
  tf_tree.cc
  $<TARGET_OBJECTS:flue_import_ros1>
  $<TARGET_OBJECTS:flue_import_ros1_bag>
)
target_include_directories(flue_import PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_import PUBLIC flue_io opencv_core
  PRIVATE flue_warnings Threads::Threads PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB PNG::PNG
          SQLite::SQLite3 yaml-cpp opencv_imgproc opencv_imgcodecs flue_ros1_sdk)
