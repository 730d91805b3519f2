# flue_pipeline: the jobs both binaries run (ARCHITECTURE.md), each an Options
# struct, a Run function that reports progress and can be cancelled, and a
# Summary. The command line and the review GUI only fill options and call them.
add_library(flue_pipeline
  dense_bands.cc
  dense_export.cc
  dense_job.cc
  dense_summary.cc
  devignette_job.cc
  fast_job.cc
  fuse_job.cc
  fuse_report.cc
  import_job.cc
  import_topics.cc
  project.cc
  suggest_job.cc
  tags_job.cc
  mission_files.cc
  wall_orthoimage.cc
  wall_rows.cc
)
target_include_directories(flue_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_pipeline PUBLIC flue_io flue_render flue_reconstruction flue_fusion flue_planning
  PRIVATE flue_warnings flue_vtk flue_import nlohmann_json::nlohmann_json opencv_imgcodecs)
