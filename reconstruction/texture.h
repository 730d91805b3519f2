#pragma once

// Texture for the height-field wall mesh, by the paper's rule: each triangle
// from the keyframe in which it projects with the largest area (in front of the
// camera, inside the image, facing it). The atlas is laid out like the wall
// grid itself (cell (i, j) is a square of texels), so neighbouring triangles
// stay neighbours in the atlas and a seam appears only where the chosen
// keyframe changes.

#include <array>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "io/camera.h"
#include "io/mesh.h"
#include "reconstruction/height_field_mesh.h"
#include "reconstruction/tracks.h"

namespace flue::recon {

struct TextureOptions {
  int texels_per_cell = 8;  // atlas texels along a grid cell's side
  // Global seam levelling (in the spirit of mvs-texturing's, per keyframe):
  // each keyframe's colours times a gain per channel, chosen by least squares
  // over the keyframe pairs that meet at a seam (where the chosen keyframe
  // changes), each pair's median colour ratio at its seam's samples weighted
  // by their number, so that the wall on both sides has the same colour in
  // both images; the gains' geometric mean is 1. Exposure, gain and the light's distance change from keyframe to
  // keyframe; without it each shows as a band.
  bool level_seams = true;
  double level_prior = 0.01;  // weight pulling each gain to 1 (a keyframe on no seam keeps 1)
  std::string Check() const;
};

struct TexturedWall {
  std::vector<std::array<Eigen::Vector2f, 3>> face_uv;  // OBJ convention: (0, 0) bottom left
  std::vector<int> face_keyframe;                       // -1: no keyframe saw it (grey)
  cv::Mat atlas;                                        // BGR
  // Per keyframe (BGR) the levelling gain (1 without levelling), and the
  // seam samples it was fitted on with the median brightness step across a
  // seam, relative, before and after levelling (per pair of keyframes that
  // meet, the median of their samples' ratio: the wall's texture cancels).
  std::vector<Eigen::Vector3d> keyframe_gain;
  std::size_t seam_samples = 0;
  double seam_step_before = 0, seam_step_after = 0;
};

// Keyframe k's cam0 image, 8-bit BGR (raw, or devignetted by the caller).
// Called from several threads at once (a few images are decoded in parallel).
using ColourImageSource = std::function<cv::Mat(int keyframe)>;

// `grid` is the summary HeightFieldMesh returned with `mesh`. Throws
// flue::InputError when they do not belong together or options are invalid.
TexturedWall TextureWall(const io::Mesh& mesh, const HeightFieldMeshSummary& grid,
                         const std::vector<Keyframe>& keyframes, const io::Camera& cam0,
                         const ColourImageSource& images, const TextureOptions& options);

// BASE.obj (v, vt, f v/vt), BASE.mtl and BASE.png, as MeshLab, Blender and
// CloudCompare read them. Throws flue::IoError when writing fails.
void WriteTexturedObj(const std::string& base, const io::Mesh& mesh, const TexturedWall& texture);

}  // namespace flue::recon
