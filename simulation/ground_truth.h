#pragma once

// Ground-truth files of a simulated flight: mesh, defects, vignetting.

#include <string>
#include <vector>

#include "io/mesh.h"
#include "io/progress.h"
#include "simulation/chimney.h"
#include "simulation/renderer.h"

namespace flue::sim {

// The wall sampled on a (theta, z) grid of about `spacing_m`, closed across the
// seam, open at top and bottom, faces facing the axis, albedo as vertex colour.
io::Mesh WallMesh(const Chimney& chimney, double spacing_m, const ProgressCallback& progress);

void WriteDefectsJson(const std::string& path, const Chimney& chimney);
void WriteVignetting(const std::string& dir, const std::vector<Vignetting>& models, int width,
                     int height);

}  // namespace flue::sim
