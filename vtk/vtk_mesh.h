#pragma once

// flue's meshes and VTK: VTK's quadric decimation and its XML PolyData files
// (.vtp: ParaView, VTK), in a target of their own so that VTK's headers and
// libraries reach only the code that uses them (the review's 3D preview, the
// unwrap job's mesh export).

#include <cstddef>
#include <string>
#include <vector>

#include "io/mesh.h"

namespace flue::vtk {

struct DecimationSummary {
  std::size_t faces_in = 0, faces_out = 0;
  double mean_edge_m = 0;  // of the result: its resolution
  double seconds = 0;
};

// At most `max_faces` faces by quadric edge collapse (vtkQuadricDecimation,
// Garland & Heckbert 1997) on the geometry alone, each remaining vertex
// coloured as the input's vertex nearest to it; the mesh as it is when it has
// no more faces. Throws flue::InputError for an invalid mesh or max_faces == 0.
io::Mesh DecimateMesh(const io::Mesh& mesh, std::size_t max_faces,
                      DecimationSummary* summary = nullptr);

// A value per vertex, written as a point data array of that name.
struct PointScalar {
  std::string name;           // e.g. "deviation_mm"
  std::vector<float> values;  // one per vertex (NaN where there is none)
};

// Binary, zlib-compressed VTK XML PolyData: points, triangles, the colours
// ("rgb") and normals where the mesh has them, and `scalars` (the first is the
// active one, which ParaView colours by). Throws flue::InputError when a
// scalar's size is not the vertex count, flue::IoError when writing fails.
void WriteVtp(const std::string& path, const io::Mesh& mesh,
              const std::vector<PointScalar>& scalars = {});

// The points, triangles (polygons are split), colours ("rgb" or the active
// scalars when they are 3-component 8-bit) and normals of a .vtp, and its
// float point arrays in `scalars` when given. flue::InputError naming the file
// when VTK cannot read it.
io::Mesh ReadVtp(const std::string& path, std::vector<PointScalar>* scalars = nullptr);

}  // namespace flue::vtk
