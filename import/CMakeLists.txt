# flue_import: recordings of other tools -> flue's data model (ARCHITECTURE.md).
# Kept out of flue_io so that zstd and lz4 reach only what imports.
#
# Hand-written here, against published specifications: the MCAP container
# (github.com/foxglove/mcap, website/docs/spec) and the XCDR1 layout of the ROS 2
# messages flue reads. Debian 12 packages no C++ MCAP library (the upstream one
# is header-only and unpackaged), and a CDR decoder for a handful of fixed
# message types is smaller than a dependency on a DDS implementation.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # libzstd-dev
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)    # liblz4-dev
find_package(ZLIB REQUIRED)                                # CRC32 (zlib1g-dev)
find_package(PNG REQUIRED)                                 # frames as PNG (libpng-dev)

add_library(flue_import
  cdr_reader.cc
  decompress.cc
  image_writer.cc
  mcap_reader.cc
  mcap_summary.cc
  png_encoder.cc
  ros_image.cc
  ros_messages.cc
)
target_include_directories(flue_import PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_import PUBLIC flue_io opencv_core
  PRIVATE flue_warnings Threads::Threads PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB PNG::PNG opencv_imgproc opencv_imgcodecs)
