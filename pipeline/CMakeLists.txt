# The report's site (pipeline/report_site/) and OpenSeadragon from its npm package
# (scripts/setup.sh runs npm install there before configuring), embedded so that
# `flue report` runs from anywhere and its reports open offline. Without the
# package the build goes on and `flue report` says what to install.
set(FLUE_REPORT_SITE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/report_site)
set(FLUE_REPORT_SITE
  ${FLUE_REPORT_SITE_DIR}/index.html
  ${FLUE_REPORT_SITE_DIR}/print.html
  ${FLUE_REPORT_SITE_DIR}/report.css
  ${FLUE_REPORT_SITE_DIR}/report.js
  ${FLUE_REPORT_SITE_DIR}/print.js
  ${FLUE_REPORT_SITE_DIR}/selftest.js
)
set(FLUE_OPENSEADRAGON
  ${FLUE_REPORT_SITE_DIR}/node_modules/openseadragon/build/openseadragon/openseadragon.min.js)
if(EXISTS ${FLUE_OPENSEADRAGON})
  list(APPEND FLUE_REPORT_SITE ${FLUE_OPENSEADRAGON})
else()
  message(WARNING "OpenSeadragon not found (${FLUE_OPENSEADRAGON}): `flue report` will refuse "
                  "to run; scripts/setup.sh installs it (npm), then configure again")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FLUE_REPORT_SITE_DIR}/package.json)
string(REPLACE ";" "|" FLUE_REPORT_SITE_LIST "${FLUE_REPORT_SITE}")
set(FLUE_REPORT_SITE_CC ${CMAKE_CURRENT_BINARY_DIR}/report_site.cc)
add_custom_command(
  OUTPUT ${FLUE_REPORT_SITE_CC}
  COMMAND ${CMAKE_COMMAND} "-DINPUTS=${FLUE_REPORT_SITE_LIST}" -DOUTPUT=${FLUE_REPORT_SITE_CC}
          -DHEADER=pipeline/report_site.h -DNAMESPACE=flue::pipeline -DFUNCTION=ReportSiteFile
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_resources.cmake
  DEPENDS ${FLUE_REPORT_SITE} ${PROJECT_SOURCE_DIR}/cmake/embed_resources.cmake
  COMMENT "Embedding pipeline/report_site/"
  VERBATIM)

# flue_pipeline: the jobs both binaries run (ARCHITECTURE.md), each an Options
# struct, a Run function that reports progress and can be cancelled, and a
# Summary. The command line and the review GUI only fill options and call them.
add_library(flue_pipeline
  dense_bands.cc
  dense_export.cc
  dense_job.cc
  dense_mesh.cc
  dense_summary.cc
  devignette_job.cc
  fast_job.cc
  fuse_job.cc
  fuse_report.cc
  import_job.cc
  import_topics.cc
  landing_job.cc
  project.cc
  report_context.cc
  report_defects.cc
  report_job.cc
  report_pyramid.cc
  ${FLUE_REPORT_SITE_CC}
  suggest_job.cc
  tags_job.cc
  elevation_job.cc
  mission_files.cc
  wall_orthoimage.cc
  wall_rows.cc
)
target_include_directories(flue_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flue_pipeline PUBLIC flue_io flue_render flue_reconstruction flue_fusion flue_planning
  PRIVATE flue_warnings flue_vtk flue_import nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
