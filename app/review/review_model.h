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
#include "io/mesh.h"
#include "io/project_db.h"
#include "planning/reinspection.h"
#include "reconstruction/axis_fit.h"

namespace flue::review {

// A flue wall folder's wall.json: the grid and the axis.
struct WallGrid {
  std::string folder;
  recon::ChimneyAxis axis;
  double mm_per_px = 1;
  int width_px = 0, height_px = 0;
  double u_min_m = 0, v_min_m = 0, v_max_m = 0;
  double deviation_range_mm = 10;         // the false-colour legend's +- range
  std::string colour_dzi, deviation_dzi;  // paths, empty when not written

  double MetresPerPx() const { return mm_per_px / 1000; }
  Eigen::Vector2d UvAt(const Eigen::Vector2d& image_px) const;
  Eigen::Vector2d ImageAt(const Eigen::Vector2d& uv) const;
  double ThetaDeg(const Eigen::Vector2d& uv) const;  // [0, 360)
  // The wall point at (u, v), `radial_m` out from the fitted surface.
  Eigen::Vector3d ChimneyPoint(const Eigen::Vector2d& uv, double radial_m = 0) const;
  Eigen::Vector3d WorldPoint(const Eigen::Vector2d& uv, double radial_m = 0) const;
  // Unit normal of the fitted surface at (u, v), pointing to the axis (into
  // the chimney, where the cameras are), world frame.
  Eigen::Vector3d WorldInwardNormal(const Eigen::Vector2d& uv) const;
};

// Reads FOLDER/wall.json (or the file itself). flue::InputError naming the
// file when it is missing or not a flue wall.json.
WallGrid ReadWallGrid(const std::string& folder_or_json);

// A Deep Zoom image (.dzi) as flue and other tools write it.
struct DeepZoomInfo {
  std::string files_dir;  // NAME_files
  std::string format = "jpg";
  int tile_px = 254, overlap = 1;
  int width = 0, height = 0;
  int max_level = 0;  // ceil(log2(max(width, height)))

  Eigen::Vector2i LevelSize(int level) const;
  double LevelScale(int level) const;  // level pixels per full-resolution pixel
  std::string TilePath(int level, int col, int row) const;
};

// flue::InputError naming the file when it is missing or lacks the Image's
// Format, TileSize, Overlap or Size.
DeepZoomInfo ReadDeepZoomInfo(const std::string& dzi_path);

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
int LevelFor(const DeepZoomInfo& dzi, double zoom);
// The tiles of LevelFor(zoom) that intersect the viewport, row by row.
std::vector<TileDraw> VisibleTiles(const DeepZoomInfo& dzi, const Viewport& view);
// The same at a given level (a coarser one to show while finer tiles load).
std::vector<TileDraw> VisibleTiles(const DeepZoomInfo& dzi, const Viewport& view, int level);
// The same tile's rectangle.
Eigen::AlignedBox2d TileImageRect(const DeepZoomInfo& dzi, const TileKey& key);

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
  void Frame(const WallGrid& wall);
};

// A mesh small enough to draw in the overview: vertices clustered on a grid
// (the cell grown until at most `max_faces` faces stay), faces that collapse
// dropped, colours averaged. Hand-written: OpenMesh's decimater keeps quality
// but takes seconds on millions of faces; an overview needs neither.
io::Mesh PreviewMesh(const io::Mesh& mesh, std::size_t max_faces, double* cell_m = nullptr);

// True when `path` is an SQLite file (a review project rather than a
// defects.json).
bool IsProjectDatabase(const std::string& path);

// An existing project; flue::InputError saying how to create one when there is
// none (ProjectDatabase itself would create it).
std::unique_ptr<io::ProjectDatabase> OpenProject(const std::string& path);
// The wall a project names; flue::InputError saying how to set one.
WallGrid ProjectWall(const io::ProjectDatabase& db, const std::string& project_path);

// The project's defects (not removed, those `filter` shows) as planning
// targets: positions on the fitted wall in the wall's chimney frame, with the
// chosen inspection pose where there is one. flue::InputError when the project
// names no wall or has no such defects.
std::vector<plan::DefectTarget> DefectTargets(const std::string& project_path,
                                              const io::DefectFilter& filter = {});
std::vector<plan::DefectTarget> DefectTargets(const WallGrid& wall,
                                              const std::vector<io::DefectRecord>& defects);

}  // namespace flue::review
