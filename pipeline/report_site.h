#pragma once

// The report's pages, stylesheet and scripts (pipeline/report_site/) and
// OpenSeadragon from its npm package, embedded at build time by
// cmake/embed_resources.cmake. OpenSeadragon is absent when the build found
// no npm package (scripts/setup.sh installs it).

#include <string_view>
#include <vector>

namespace flue::pipeline {

const char* ReportSiteFile(std::string_view file_name);  // nullptr if none
std::vector<std::string_view> ReportSiteFileNames();

}  // namespace flue::pipeline
