#pragma once

// How each ground-truth defect of a simulated flight stands out in a deviation
// layer that flue unwrap wrote (wall.json + deviation_mm.tif). The defects come
// from the simulator's defects.json, whose (u, v) are arc length at the
// chimney's mean radius and height: unwrap with that axis (TrueAxis) so the
// pixel grids agree.
//   inside: a box defect shrunk by 1 cm a side; a crack's pixels within half
//           its width (at least half a pixel) of its centre line;
//   ring:   the wall 3-8 cm outside a box, 2-5 cm from a crack's line;
//   background: the plane through the ring's values (least squares over its
//           pixels), subtracted from both, so that the wall's own slope (the
//           layer ramps within ~0.2 m of an octagon's corner) is not noise;
//   signal: median(inside) - median(ring), + deeper; sigma: 1.4826 MAD(ring).

#include <string>
#include <vector>

#include "reconstruction/axis_fit.h"

namespace flue::io::testing {

struct DefectContrast {
  int id = 0;
  std::string type;
  double depth_mm = 0, width_mm = 0;  // width: cracks only
  double covered = 0;                 // fraction of `inside` with a value
  double ring_covered = 0;            // fraction of the background ring with a value
  double signal_mm = 0, sigma_mm = 0;
  double Sigmas() const { return sigma_mm > 0 ? signal_mm / sigma_mm : 0; }
  // The mesh holds the defect and the ring its background is fitted on (70 % of each): at the
  // edge of a flight's coverage a mesh may reach over a defect it has no background for.
  bool Measurable() const { return covered >= 0.7 && ring_covered >= 0.7; }
};

std::vector<DefectContrast> DefectContrasts(const std::string& wall_dir,
                                            const std::string& defects_json);

// The simulator's chimney axis: z through the origin, at `mean_radius_m`.
io::ChimneyAxis TrueAxis(double mean_radius_m);

}  // namespace flue::io::testing
