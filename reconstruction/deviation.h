#pragma once

// The depth-deviation layer of the unwrapped wall: each vertex's radial offset
// from the fitted surface, minus that offset smoothed by Laplacian filtering over
// the mesh (OpenMesh), so the low-frequency shape (ovality, octagonal panels,
// bulges) goes and bricks, joints and cracks stay.

#include <string>
#include <vector>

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

}  // namespace flue::recon
