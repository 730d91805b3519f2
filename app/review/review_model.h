#pragma once

// The review GUI's logic without GL (issue: operator review): the wall's pixel
// grid and its frames (wall.json), a viewport over it, the Deep Zoom tiles a
// viewport needs, and the flight's images that saw a wall point. flue-review
// draws what this computes; the tests check it without a display.
//
// Coordinates: "image" pixels are the unwrapped wall's full-resolution grid
// (x right, y down, 0 at the top-left corner, pixel centres at +0.5); (u, v)
// are metres on the wall (wall.json's pixel_grid); the chimney frame is the
// fitted axis's (z up the axis, theta from +x); "world" is the mesh's frame,
// which is the frame of the poses the mesh was made from.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/dataset.h"
#include "io/deep_zoom.h"
#include "io/mesh.h"
#include "io/project_db.h"
#include "io/wall_file.h"
#include "planning/reinspection.h"

namespace flue::review {

// What the screen shows: `centre` is the image pixel at the middle of a
// `screen_px` window, `zoom` screen pixels per image pixel.
struct Viewport {
  Eigen::Vector2d screen_px{1280, 800};
  Eigen::Vector2d centre{0, 0};
  double zoom = 1;

  Eigen::Vector2d ImageAt(const Eigen::Vector2d& screen) const;
  Eigen::Vector2d ScreenAt(const Eigen::Vector2d& image) const;
  void Pan(const Eigen::Vector2d& screen_delta);  // the image follows the drag
  // Zooms by `factor` keeping the image point under `screen` in place; zoom
  // stays within [min_zoom, max_zoom].
  void ZoomAbout(const Eigen::Vector2d& screen, double factor, double min_zoom = 1e-4,
                 double max_zoom = 64);
  void Fit(const Eigen::Vector2i& image_size);  // the whole image, centred
};

struct TileKey {
  int level = 0, col = 0, row = 0;
  bool operator==(const TileKey&) const = default;
};

// A tile to draw: its file, and where its pixels go in image pixels (the tile
// file includes the overlap, so `image_rect` covers it too).
struct TileDraw {
  TileKey key;
  Eigen::AlignedBox2d image_rect;
};

// The coarsest level with at least one level pixel per screen pixel (the
// finest level when zoomed in further).
int LevelFor(const io::DeepZoomInfo& dzi, double zoom);
// The tiles of LevelFor(zoom) that intersect the viewport, row by row.
std::vector<TileDraw> VisibleTiles(const io::DeepZoomInfo& dzi, const Viewport& view);
// The same at a given level (a coarser one to show while finer tiles load).
std::vector<TileDraw> VisibleTiles(const io::DeepZoomInfo& dzi, const Viewport& view, int level);
// The same tile's rectangle.
Eigen::AlignedBox2d TileImageRect(const io::DeepZoomInfo& dzi, const TileKey& key);

// One image of the flight that saw a wall point.
struct SourceView {
  std::size_t camera = 0;  // index into Dataset::cameras
  std::size_t frame = 0;   // index into that camera's frames
  std::string path;        // the image file
  Eigen::Vector2d pixel{0, 0};
  double distance_m = 0;
  double angle_deg = 0;  // between the view ray and the wall normal
  double score = 0;      // higher is better: frontal and central
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();  // the vehicle then
};

struct SourceViewOptions {
  double max_angle_deg = 70;
  double max_distance_m = 6;
  std::size_t max_views = 12;
};

// The images (every camera, every frame with a pose) in which `point` lies
// inside the image, in front, facing `inward_normal`; best first. `score` is
// cos(angle) x (1 - 0.5 r^2), r the pixel's distance from the image centre
// over the half diagonal: a frontal, central view shows the defect least
// distorted and, for the lens, sharpest.
std::vector<SourceView> ImagesSeeing(const io::Dataset& flight, const Eigen::Vector3d& point,
                                     const Eigen::Vector3d& inward_normal,
                                     const SourceViewOptions& options = {});

// The 3D view's camera: orbiting `target` (world frame) at `distance_m`,
// `yaw_deg` about the chimney axis `up`, `pitch_deg` above the horizontal.
struct OrbitCamera {
  Eigen::Vector3d target{0, 0, 0};
  Eigen::Vector3d up{0, 0, 1};
  double yaw_deg = -90, pitch_deg = 20, distance_m = 20;
  double fov_deg = 50, near_m = 0.05, far_m = 500;

  Eigen::Vector3d Eye() const;
  // OpenGL clip from world (column-major when copied as floats).
  Eigen::Matrix4d ClipFromWorld(double aspect) const;
  // Window pixels (x right, y down) of a world point; nullopt behind the eye.
  std::optional<Eigen::Vector2d> ScreenAt(const Eigen::Vector3d& world,
                                          const Eigen::Vector2d& screen_px) const;
  // Looks at the whole chimney from outside, above its middle.
  void Frame(const io::WallImageGrid& wall);
};

// A mesh small enough to draw in the overview: at most `max_faces` faces by
// VTK's quadric decimation (vtk::DecimateMesh), colours carried over; the mesh
// itself when small enough. `resolution_m`: the result's mean edge length (0
// when nothing was removed).
io::Mesh PreviewMesh(const io::Mesh& mesh, std::size_t max_faces, double* resolution_m = nullptr);

}  // namespace flue::review
