#pragma once

// Floors to land on, for the landing-spot work (issue 25): a chimney floor (rubble heaps,
// loose bricks, an ash-hopper opening, a flue inlet in the wall, soot patches) and an outdoor
// yard or flat roof (boxes, pipes, a low wall, a flat pad), drawn at random from a seed.
// A scene is an analytic height field z = HeightAt(x, y) over a square centred on the world
// origin (z up, the floor's datum at floor_z_m), with a material and an albedo everywhere, so
// that the ground truth (height map, safe mask) and the down camera's images
// (simulation/floor_scene_renderer.h) come from the same surface.
//
// Ground truth, at any cell size:
//   TrueHeightMap: per cell the highest of 3 x 3 samples spread over the cell (a thin pipe or a
//   brick's edge is not lost between cell centres); -inf where the cell's centre lies over a
//   hole (the ash hopper: no landable ground at all), +inf where it lies in the chimney's wall
//   (masonry rising out of the map; the height field's wall_height_m is only what the camera
//   sees of it). Stored in an io::ElevationGrid with variance 0 and one observation per cell.
//   TrueSafeMask, for a vehicle of footprint radius r: cell c is safe when
//     (a) every cell whose centre lies within r of c's centre is inside the grid and has a
//         finite height (no hole, nothing off the map);
//     (b) the least-squares plane z = a x + b y + d through those cells' heights has a slope
//         atan(|(a, b)|) <= max_slope_deg;
//     (c) every one of those cells lies within +-height_tol_m of that plane (nothing sticks up
//         more than height_tol_m, nothing drops away more than height_tol_m).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/elevation_grid.h"

namespace flue::sim {

enum class FloorKind { kChimney, kYard };
// "chimney" or "yard"; InputError for anything else.
FloorKind ParseFloorKind(const std::string& name);
std::string FloorKindName(FloorKind kind);

enum class FloorMaterial : std::uint8_t {
  kConcrete,  // chimney floor, yard paving
  kSoot,      // dark patches, slightly heaped
  kBrick,     // loose bricks, the chimney's wall
  kRubble,    // heaps of broken brick and mortar
  kHole,      // the ash hopper's opening (its far bottom, deep down)
  kMetal,     // boxes, pipes (yard)
  kPad,       // the yard's flat landing pad
};

struct FloorSceneOptions {
  FloorKind kind = FloorKind::kChimney;
  double size_m = 5.0;             // side of the square scene, centred on the origin; [1, 50] m
  double chimney_radius_m = 2.0;   // chimney: the inner wall's radius, < size_m / 2
  double wall_height_m = 2.0;      // chimney: the wall above the floor in the height field
  double floor_z_m = 0.0;          // the floor's datum (world z)
  double clutter = 1.0;            // scales how many objects are strewn; [0, 5], 0 = bare floor
  bool textureless = false;        // albedo without grain or stains (the little-texture case)
  double light = 1.0;              // scales the LED and ambient light; (0, 2], e.g. 0.1 = low light

  std::string Check() const;  // empty when usable
};

// One object of a scene, for the ground truth's JSON and for tests.
struct FloorObject {
  enum class Shape { kHeap, kBox, kPipe, kHole, kInlet, kSoot, kPad, kWall };
  Shape shape = Shape::kBox;
  FloorMaterial material = FloorMaterial::kConcrete;
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_m = Eigen::Vector2d::Zero();  // box/hole/pad/inlet half extents; heap
                                                     // and soot: (sigma or radius, 0); pipe:
                                                     // (half length, radius)
  double yaw_rad = 0;                                // box, hole, pad, pipe, inlet axis
  double height_m = 0;                               // above the floor (heap peak, box top)
};

struct FloorSurface {
  double height_m = 0;  // world z; -inf over a hole
  FloorMaterial material = FloorMaterial::kConcrete;
  bool in_wall = false;  // the chimney's masonry (height_m is the wall's rendered top)
};

class FloorScene {
 public:
  // Draws a scene from `seed` (the same seed and options give the same scene). Throws
  // flue::InputError when the options are not usable.
  FloorScene(const FloorSceneOptions& options, std::uint64_t seed);

  const FloorSceneOptions& options() const { return options_; }
  const std::vector<FloorObject>& objects() const { return objects_; }
  double half_size_m() const { return options_.size_m / 2; }

  // The surface at (x, y): outside the scene's square, the bare floor.
  FloorSurface SurfaceAt(double x, double y) const;
  double HeightAt(double x, double y) const { return SurfaceAt(x, y).height_m; }
  // Albedo in [0, 1] of a point on the surface (grain and stains unless textureless).
  float AlbedoAt(double x, double y, FloorMaterial material) const;
  // Highest finite height anywhere in the scene (walls included).
  double MaxHeight() const;

  // The ground-truth height map (see the file comment) on a grid covering the scene's square.
  io::ElevationGrid TrueHeightMap(double cell_m) const;
  // The objects and options as JSON text, for ground_truth/floor.json.
  std::string DescribeJson() const;

 private:
  void AddChimneyObjects(std::uint64_t seed);
  void AddYardObjects(std::uint64_t seed);
  double BaseHeight(double x, double y) const;

  FloorSceneOptions options_;
  std::uint64_t seed_;
  Eigen::Vector2d slope_ = Eigen::Vector2d::Zero();  // yard: the roof's pitch (dz/dx, dz/dy)
  std::vector<FloorObject> objects_;
};

struct SafetyCriteria {
  double radius_m = 0.25;      // the vehicle's footprint radius
  double height_tol_m = 0.03;  // largest step up or down from the fitted plane
  double max_slope_deg = 10;   // steepest plane to land on

  std::string Check() const;  // empty when usable
};

// The safe mask of the file comment: one byte per cell of `truth`, 1 = safe, in its order.
std::vector<std::uint8_t> TrueSafeMask(const io::ElevationGrid& truth,
                                       const SafetyCriteria& criteria);

}  // namespace flue::sim
