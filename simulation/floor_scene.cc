#include "simulation/floor_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <nlohmann/json.hpp>

#include "io/error.h"
#include "simulation/noise.h"

namespace flue::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHoleDepthM = 1.0;  // the ash hopper's bottom, for the camera
constexpr double kInletDropM = 0.12;  // the flue inlet's floor below the chimney's

// A random draw from (key, index) in [lo, hi).
double Draw(std::uint64_t key, std::uint64_t index, double lo, double hi) {
  return lo + (hi - lo) * Uniform(Hash(key, index));
}

int Count(double clutter, std::uint64_t key, double lo, double hi) {
  return static_cast<int>(std::lround(clutter * Draw(key, 0, lo, hi)));
}

// (x, y) in an object's frame: along its yaw and across it.
Eigen::Vector2d Local(const FloorObject& o, double x, double y) {
  const double c = std::cos(o.yaw_rad), s = std::sin(o.yaw_rad);
  const double dx = x - o.centre_m.x(), dy = y - o.centre_m.y();
  return {c * dx + s * dy, -s * dx + c * dy};
}

bool InsideBox(const FloorObject& o, double x, double y) {
  const Eigen::Vector2d q = Local(o, x, y);
  return std::abs(q.x()) <= o.half_m.x() && std::abs(q.y()) <= o.half_m.y();
}

// Bounding radius of an object's footprint, for a quick rejection.
double ReachM(const FloorObject& o) {
  switch (o.shape) {
    case FloorObject::Shape::kHeap:
      return 3 * o.half_m.x();
    case FloorObject::Shape::kSoot:
      return o.half_m.x();
    case FloorObject::Shape::kPipe:
      return o.half_m.x() + o.half_m.y();
    default:
      return o.half_m.norm();
  }
}

const char* ShapeName(FloorObject::Shape s) {
  switch (s) {
    case FloorObject::Shape::kHeap: return "heap";
    case FloorObject::Shape::kBox: return "box";
    case FloorObject::Shape::kPipe: return "pipe";
    case FloorObject::Shape::kHole: return "hole";
    case FloorObject::Shape::kInlet: return "inlet";
    case FloorObject::Shape::kSoot: return "soot";
    case FloorObject::Shape::kPad: return "pad";
    case FloorObject::Shape::kWall: return "wall";
  }
  return "?";
}

}  // namespace

FloorKind ParseFloorKind(const std::string& name) {
  if (name == "chimney") return FloorKind::kChimney;
  if (name == "yard") return FloorKind::kYard;
  throw InputError("floor '" + name + "': use chimney or yard");
}

std::string FloorKindName(FloorKind kind) { return kind == FloorKind::kChimney ? "chimney" : "yard"; }

std::string FloorSceneOptions::Check() const {
  if (!(size_m >= 1 && size_m <= 50)) return "floor scene size must be in [1, 50] m";
  if (kind == FloorKind::kChimney && !(chimney_radius_m > 0.5 && chimney_radius_m < size_m / 2))
    return "chimney floor radius must be in (0.5 m, half the scene size)";
  if (!(wall_height_m > 0 && wall_height_m <= 20)) return "wall height must be in (0, 20] m";
  if (!std::isfinite(floor_z_m)) return "floor z must be finite";
  if (!(clutter >= 0 && clutter <= 5)) return "clutter must be in [0, 5]";
  if (!(light > 0 && light <= 2)) return "light must be in (0, 2]";
  return {};
}

std::string SafetyCriteria::Check() const {
  if (!(radius_m > 0 && radius_m < 10)) return "vehicle radius must be in (0, 10) m";
  if (!(height_tol_m > 0 && height_tol_m < 1)) return "height tolerance must be in (0, 1) m";
  if (!(max_slope_deg >= 0 && max_slope_deg < 60)) return "maximum slope must be in [0, 60) deg";
  return {};
}

FloorScene::FloorScene(const FloorSceneOptions& options, std::uint64_t seed)
    : options_(options), seed_(seed) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  if (options.kind == FloorKind::kChimney) {
    AddChimneyObjects(Hash(seed, 0xc41));
  } else {
    AddYardObjects(Hash(seed, 0x7a2d));
  }
}

void FloorScene::AddChimneyObjects(std::uint64_t key) {
  const double radius = options_.chimney_radius_m, c = options_.clutter;
  // A point in the floor's disc, at least `margin` from the wall.
  const auto in_disc = [&](std::uint64_t k, double margin) {
    const double r = std::max(0.0, radius - margin) * std::sqrt(Uniform(Hash(k, 1)));
    const double a = 2 * M_PI * Uniform(Hash(k, 2));
    return Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
  };
  FloorObject wall;
  wall.shape = FloorObject::Shape::kWall;
  wall.material = FloorMaterial::kBrick;
  wall.half_m = Eigen::Vector2d(radius, 0);
  wall.height_m = options_.wall_height_m;
  objects_.push_back(wall);
  // The flue inlet: a duct through the wall, its floor a step below the chimney's.
  FloorObject inlet;
  inlet.shape = FloorObject::Shape::kInlet;
  inlet.material = FloorMaterial::kSoot;
  inlet.yaw_rad = 2 * M_PI * Uniform(Hash(key, 10));
  inlet.half_m = Eigen::Vector2d(0.5, Draw(key, 11, 0.2, 0.35));
  inlet.centre_m = (radius + 0.5) * Eigen::Vector2d(std::cos(inlet.yaw_rad), std::sin(inlet.yaw_rad));
  inlet.height_m = -kInletDropM;
  objects_.push_back(inlet);
  if (Uniform(Hash(key, 12)) < 0.75) {  // the ash hopper's opening
    FloorObject hole;
    hole.shape = FloorObject::Shape::kHole;
    hole.material = FloorMaterial::kHole;
    hole.centre_m = in_disc(Hash(key, 13), 0.8);
    hole.half_m = Eigen::Vector2d(Draw(key, 14, 0.2, 0.45), Draw(key, 15, 0.2, 0.45));
    hole.yaw_rad = M_PI * Uniform(Hash(key, 16));
    objects_.push_back(hole);
  }
  for (int n = Count(c, Hash(key, 20), 2, 6), k = 0; k < n; ++k) {  // soot patches
    const std::uint64_t s = Hash(key, 21, k);
    FloorObject o;
    o.shape = FloorObject::Shape::kSoot;
    o.material = FloorMaterial::kSoot;
    o.centre_m = in_disc(s, 0.1);
    o.half_m = Eigen::Vector2d(Draw(s, 3, 0.2, 0.6), 0);
    o.height_m = Draw(s, 4, 0.0, 0.012);  // a flat mound, within any landing tolerance
    objects_.push_back(o);
  }
  for (int n = Count(c, Hash(key, 30), 1, 4), k = 0; k < n; ++k) {  // rubble heaps
    const std::uint64_t s = Hash(key, 31, k);
    FloorObject o;
    o.shape = FloorObject::Shape::kHeap;
    o.material = FloorMaterial::kRubble;
    o.centre_m = in_disc(s, 0.0);
    o.half_m = Eigen::Vector2d(Draw(s, 3, 0.12, 0.4), 0);
    o.height_m = Draw(s, 4, 0.08, 0.35);
    objects_.push_back(o);
  }
  for (int n = Count(c, Hash(key, 40), 3, 12), k = 0; k < n; ++k) {  // loose bricks
    const std::uint64_t s = Hash(key, 41, k);
    FloorObject o;
    o.shape = FloorObject::Shape::kBox;
    o.material = FloorMaterial::kBrick;
    o.centre_m = in_disc(s, 0.15);
    const bool on_edge = Uniform(Hash(s, 5)) < 0.3;
    o.half_m = Eigen::Vector2d(0.1075, on_edge ? 0.0325 : 0.05125);  // 215 x 102.5 x 65 mm
    o.height_m = on_edge ? 0.1025 : 0.065;
    o.yaw_rad = M_PI * Uniform(Hash(s, 6));
    objects_.push_back(o);
  }
}

void FloorScene::AddYardObjects(std::uint64_t key) {
  const double half = half_size_m(), c = options_.clutter;
  const auto anywhere = [&](std::uint64_t k, double margin) {
    return Eigen::Vector2d(Draw(k, 1, -half + margin, half - margin),
                           Draw(k, 2, -half + margin, half - margin));
  };
  // A flat roof's or a yard's fall: up to 4 degrees.
  const double pitch = std::tan(Draw(key, 1, 0, 4) * M_PI / 180), dir = 2 * M_PI * Uniform(Hash(key, 2));
  slope_ = pitch * Eigen::Vector2d(std::cos(dir), std::sin(dir));
  if (Uniform(Hash(key, 10)) < 0.7) {  // the landing pad, put down before the clutter
    FloorObject o;
    o.shape = FloorObject::Shape::kPad;
    o.material = FloorMaterial::kPad;
    o.centre_m = anywhere(Hash(key, 11), 1.0);
    const double side = Draw(key, 12, 0.5, 0.8);
    o.half_m = Eigen::Vector2d(side, side);
    o.yaw_rad = M_PI * Uniform(Hash(key, 13));
    o.height_m = 0.03;
    objects_.push_back(o);
  }
  if (Uniform(Hash(key, 20)) < 0.8) {  // a low wall
    FloorObject o;
    o.shape = FloorObject::Shape::kBox;
    o.material = FloorMaterial::kBrick;
    o.centre_m = anywhere(Hash(key, 21), 0.5);
    o.half_m = Eigen::Vector2d(Draw(key, 22, 0.75, 2.0), 0.1);
    o.yaw_rad = M_PI * Uniform(Hash(key, 23));
    o.height_m = Draw(key, 24, 0.4, 1.0);
    objects_.push_back(o);
  }
  for (int n = Count(c, Hash(key, 30), 2, 6), k = 0; k < n; ++k) {  // boxes
    const std::uint64_t s = Hash(key, 31, k);
    FloorObject o;
    o.shape = FloorObject::Shape::kBox;
    o.material = FloorMaterial::kMetal;
    o.centre_m = anywhere(s, 0.2);
    o.half_m = Eigen::Vector2d(Draw(s, 3, 0.15, 0.4), Draw(s, 4, 0.15, 0.4));
    o.yaw_rad = M_PI * Uniform(Hash(s, 5));
    o.height_m = Draw(s, 6, 0.2, 0.6);
    objects_.push_back(o);
  }
  for (int n = Count(c, Hash(key, 40), 1, 3), k = 0; k < n; ++k) {  // pipes lying on the ground
    const std::uint64_t s = Hash(key, 41, k);
    FloorObject o;
    o.shape = FloorObject::Shape::kPipe;
    o.material = FloorMaterial::kMetal;
    o.centre_m = anywhere(s, 0.3);
    o.half_m = Eigen::Vector2d(Draw(s, 3, 0.5, 1.5), Draw(s, 4, 0.03, 0.12));
    o.yaw_rad = M_PI * Uniform(Hash(s, 5));
    o.height_m = 2 * o.half_m.y();
    objects_.push_back(o);
  }
}

double FloorScene::BaseHeight(double x, double y) const {
  // A few millimetres of unevenness at half a metre: well within any landing tolerance.
  return options_.floor_z_m + slope_.x() * x + slope_.y() * y +
         0.004 * (ValueNoise(x / 0.5, y / 0.5, seed_ ^ 0xba5e) - 0.5);
}

FloorSurface FloorScene::SurfaceAt(double x, double y) const {
  const double base = BaseHeight(x, y);
  FloorSurface s{base, options_.kind == FloorKind::kChimney ? FloorMaterial::kConcrete
                                                            : FloorMaterial::kConcrete};
  const auto raise = [&](double h, FloorMaterial m) {
    if (h > s.height_m) s = {h, m};
  };
  // Walls and holes decide alone; the rest piles up (the highest surface shows).
  for (const FloorObject& o : objects_) {
    if (o.shape == FloorObject::Shape::kWall) {
      if (std::hypot(x, y) <= o.half_m.x()) continue;
      bool in_inlet = false;
      for (const FloorObject& i : objects_) {
        in_inlet |= i.shape == FloorObject::Shape::kInlet && InsideBox(i, x, y);
      }
      if (in_inlet) return {base - kInletDropM, FloorMaterial::kSoot};
      return {base + o.height_m, FloorMaterial::kBrick, true};
    }
    if (o.shape == FloorObject::Shape::kHole && InsideBox(o, x, y)) {
      return {-kInf, FloorMaterial::kHole};
    }
  }
  for (const FloorObject& o : objects_) {
    const double dx = x - o.centre_m.x(), dy = y - o.centre_m.y();
    const double reach = ReachM(o);
    if (dx * dx + dy * dy > reach * reach) continue;
    switch (o.shape) {
      case FloorObject::Shape::kHeap: {
        const double sigma = o.half_m.x(), d2 = (dx * dx + dy * dy) / (sigma * sigma);
        const double dome = o.height_m * std::exp(-0.5 * d2);
        // Broken bricks on the heap: bumps of a few centimetres, 6 cm across.
        const double bumps = 0.25 * o.height_m * std::exp(-0.5 * d2) *
                             ValueNoise(x / 0.06, y / 0.06, seed_ ^ 0x4ea9);
        raise(base + dome + bumps, FloorMaterial::kRubble);
        break;
      }
      case FloorObject::Shape::kSoot: {
        const double d2 = (dx * dx + dy * dy) / (o.half_m.x() * o.half_m.x());
        if (d2 < 1) raise(base + o.height_m * (1 - d2) + 1e-6, FloorMaterial::kSoot);
        break;
      }
      case FloorObject::Shape::kBox:
      case FloorObject::Shape::kPad:
        if (InsideBox(o, x, y)) raise(base + o.height_m, o.material);
        break;
      case FloorObject::Shape::kPipe: {
        const Eigen::Vector2d q = Local(o, x, y);
        const double r = o.half_m.y();
        if (std::abs(q.x()) <= o.half_m.x() && std::abs(q.y()) < r) {
          raise(base + r + std::sqrt(r * r - q.y() * q.y()), o.material);
        }
        break;
      }
      default:
        break;
    }
  }
  return s;
}

float FloorScene::AlbedoAt(double x, double y, FloorMaterial m) const {
  double base = 0.3, grain = 0.25;
  switch (m) {
    case FloorMaterial::kConcrete: base = 0.35; grain = 0.3; break;
    case FloorMaterial::kSoot: base = 0.08; grain = 0.06; break;
    case FloorMaterial::kBrick: base = 0.3; grain = 0.2; break;
    case FloorMaterial::kRubble: base = 0.25; grain = 0.35; break;
    case FloorMaterial::kHole: base = 0.03; grain = 0.02; break;
    case FloorMaterial::kMetal: base = 0.45; grain = 0.15; break;
    case FloorMaterial::kPad: base = 0.55; grain = 0.2; break;
  }
  if (options_.textureless) return static_cast<float>(base);
  // Grain at 1.5 cm and 5 mm, stains at 30 cm (enough for a 5 x 5 window at 2 m).
  const std::uint64_t salt = seed_ ^ (0x9a1 + static_cast<std::uint64_t>(m));
  const double fine = ValueNoise(x / 0.005, y / 0.005, salt) - 0.5;
  const double mid = ValueNoise(x / 0.015, y / 0.015, salt + 1) - 0.5;
  const double stain = ValueNoise(x / 0.3, y / 0.3, salt + 2) - 0.5;
  const double a = base * (1 + 0.6 * stain) + grain * (0.6 * mid + 0.4 * fine);
  return static_cast<float>(std::clamp(a, 0.01, 1.0));
}

double FloorScene::MaxHeight() const {
  double top = options_.floor_z_m + 0.01;
  for (const FloorObject& o : objects_) top = std::max(top, options_.floor_z_m + 1.25 * o.height_m);
  const double tilt = slope_.norm() * half_size_m() * std::sqrt(2.0);
  return top + tilt + 0.01;
}

io::ElevationGrid FloorScene::TrueHeightMap(double cell_m) const {
  if (!(cell_m > 0)) throw InputError("ground-truth cell size must be positive");
  const int n = std::max(1, static_cast<int>(std::floor(options_.size_m / cell_m)));
  const double span = n * cell_m;
  io::ElevationGrid g = io::ElevationGrid::Unmeasured(n, n, cell_m, Eigen::Vector2d::Constant(-span / 2));
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d c = g.CentreOf(i, j);
      const FloorSurface centre = SurfaceAt(c.x(), c.y());
      double h = centre.in_wall ? kInf : centre.height_m;
      if (std::isfinite(h)) {
        for (int b = -1; b <= 1; ++b) {
          for (int a = -1; a <= 1; ++a) {
            const FloorSurface s = SurfaceAt(c.x() + a * cell_m / 3, c.y() + b * cell_m / 3);
            if (std::isfinite(s.height_m)) h = std::max(h, s.in_wall ? kInf : s.height_m);
          }
        }
      }
      const std::size_t k = g.Index(i, j);
      g.height_m[k] = static_cast<float>(h);
      g.variance_m2[k] = 0;
      g.observations[k] = 1;
    }
  }
  return g;
}

std::string FloorScene::DescribeJson() const {
  nlohmann::json j;
  j["kind"] = FloorKindName(options_.kind);
  j["seed"] = seed_;
  j["size_m"] = options_.size_m;
  j["floor_z_m"] = options_.floor_z_m;
  j["clutter"] = options_.clutter;
  j["textureless"] = options_.textureless;
  j["light"] = options_.light;
  if (options_.kind == FloorKind::kChimney) j["chimney_radius_m"] = options_.chimney_radius_m;
  j["slope"] = {slope_.x(), slope_.y()};
  j["objects"] = nlohmann::json::array();
  for (const FloorObject& o : objects_) {
    j["objects"].push_back({{"shape", ShapeName(o.shape)},
                            {"centre_m", {o.centre_m.x(), o.centre_m.y()}},
                            {"half_m", {o.half_m.x(), o.half_m.y()}},
                            {"yaw_rad", o.yaw_rad},
                            {"height_m", o.height_m}});
  }
  return j.dump(2);
}

std::vector<std::uint8_t> TrueSafeMask(const io::ElevationGrid& truth,
                                       const SafetyCriteria& criteria) {
  if (const std::string error = criteria.Check(); !error.empty()) throw InputError(error);
  if (const std::string error = truth.Check(); !error.empty()) throw InputError(error);
  const double c = truth.cell_m;
  const int reach = static_cast<int>(std::floor(criteria.radius_m / c + 1e-9));
  std::vector<Eigen::Vector2i> disc;
  for (int b = -reach; b <= reach; ++b) {
    for (int a = -reach; a <= reach; ++a) {
      if ((a * a + b * b) * c * c <= criteria.radius_m * criteria.radius_m + 1e-12) disc.push_back({a, b});
    }
  }
  const double max_gradient = std::tan(criteria.max_slope_deg * M_PI / 180);
  std::vector<std::uint8_t> safe(truth.height_m.size(), 0);
  std::vector<double> z(disc.size());
  for (int j = 0; j < truth.height; ++j) {
    for (int i = 0; i < truth.width; ++i) {
      // (a) the whole footprint on finite ground.
      bool ok = true;
      Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
      Eigen::Vector3d atz = Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < disc.size() && ok; ++k) {
        const int u = i + disc[k].x(), v = j + disc[k].y();
        ok = truth.Contains(u, v) && std::isfinite(truth.height_m[truth.Index(u, v)]);
        if (!ok) break;
        z[k] = truth.height_m[truth.Index(u, v)];
        const Eigen::Vector3d row(disc[k].x() * c, disc[k].y() * c, 1);
        ata += row * row.transpose();
        atz += row * z[k];
      }
      if (!ok) continue;
      // (b) the least-squares plane's slope, (c) every cell within the tolerance of it.
      const Eigen::Vector3d plane = ata.ldlt().solve(atz);
      if (plane.head<2>().norm() > max_gradient) continue;
      for (std::size_t k = 0; k < disc.size() && ok; ++k) {
        const double fit = plane.x() * disc[k].x() * c + plane.y() * disc[k].y() * c + plane.z();
        ok = std::abs(z[k] - fit) <= criteria.height_tol_m;
      }
      safe[truth.Index(i, j)] = ok ? 1 : 0;
    }
  }
  return safe;
}

}  // namespace flue::sim
