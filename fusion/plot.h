#pragma once

// The fusion plot (like the inspection paper's Figs. 18-19): over time, one panel
// each for x, y, z (m) and yaw (deg) with every source and the fused trajectory, and,
// with a truth, the yaw error (deg) and position error (m) of each against it.
// Drawn with OpenCV into a PNG.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/trajectory.h"

namespace flue::fusion {

struct PlotSeries {
  std::string name;
  std::array<std::uint8_t, 3> bgr{0, 0, 0};
  const io::Trajectory* poses = nullptr;
  int thickness = 1;
};

struct PlotOptions {
  int width_px = 1600;
  int panel_height_px = 240;
  std::string title;
};

// Throws flue::InputError without series, flue::IoError when writing fails.
void WriteFusionPlot(const std::string& png_path, const std::vector<PlotSeries>& series,
                     const io::Trajectory* truth, const PlotOptions& options);

}  // namespace flue::fusion
