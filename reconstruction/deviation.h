#pragma once

// The depth-deviation layer of the unwrapped wall: each vertex's radial offset
// from the fitted surface, minus that offset smoothed by Laplacian filtering over
// the mesh (OpenMesh), so the low-frequency shape (ovality, octagonal panels,
// bulges) goes and bricks, joints and cracks stay.

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "io/mesh.h"

namespace flue::recon {

struct DeviationOptions {
  // Umbrella-operator passes: the removed shape is smoother than about
  // edge * sqrt(iterations * lambda). 200 passes on a 2 cm mesh: ~20 cm.
  int iterations = 200;
  double lambda = 0.5;  // (0, 1]

  std::string Check() const;
};

// `radial_m`: per vertex of `mesh`, + outward (UnwrappedMesh::radial_m of the
// unwrapped mesh's source vertices). Returns the deviation per vertex, metres.
// Throws flue::InputError when the sizes differ or the options are invalid.
std::vector<double> DeviationLayer(const io::Mesh& mesh, const std::vector<double>& radial_m,
                                   const DeviationOptions& options = {});

// The deviation layer for the eye: CV_32FC1 millimetres to BGR with the turbo
// colour map over [-range_mm, +range_mm] (deeper = warmer), NaN (no wall) black,
// and a legend bar with its scale along the bottom.
cv::Mat FalseColourDeviation(const cv::Mat& deviation_mm, double range_mm);

}  // namespace flue::recon
