#include "reconstruction/height_field_mesh.h"

#include <chrono>
#include <cmath>
#include <optional>

#include "io/error.h"
#include "io/stopwatch.h"
#include "reconstruction/wall_surface_fit.h"

namespace flue::recon {

std::string HeightFieldMeshOptions::Check() const {
  if (!(cell_m > 0)) return "mesh cell must be positive";
  if (!(smoothing_m > 0)) return "mesh smoothing must be positive";
  if (!(robust_threshold_m > 0)) return "robust threshold must be positive";
  if (!(min_support >= 0)) return "support threshold must not be negative";
  if (!(max_offset_m > 0)) return "wall offset limit must be positive";
  return {};
}

io::Mesh HeightFieldMesh(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Matrix<std::uint8_t, 3, 1>>& colours,
                         const HeightFieldMeshOptions& o, HeightFieldMeshSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (!colours.empty() && colours.size() != points.size())
    throw InputError("height-field mesh: colours do not match the points");
  HeightFieldMeshSummary local;
  HeightFieldMeshSummary& sum = summary != nullptr ? *summary : local;
  sum = {};
  AxisFitOptions fit;
  fit.cone = o.cone;
  sum.axis = FitChimneyAxis(points, fit);
  const Eigen::Isometry3d chimney_from_world = sum.axis.ChimneyFromWorld();
  std::vector<WallSample> samples;
  samples.reserve(points.size());
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> sample_colours;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d c = chimney_from_world * points[k];
    const double offset = std::hypot(c.x(), c.y()) - sum.axis.RadiusAt(c.z());
    if (std::abs(offset) > o.max_offset_m) continue;
    samples.push_back({std::atan2(c.y(), c.x()), c.z(), offset});
    if (!colours.empty()) sample_colours.push_back(colours[k]);
  }
  if (samples.size() < 20)
    throw InputError(
        "height-field mesh: fewer than 20 points within the wall band of the fitted axis; the "
        "points do not look like a chimney wall");
  // A polygonal section's corners, sharper than the smoothing length, go into
  // the profile and the grid fits the rest.
  std::optional<SectionProfile> profile;
  if (o.section_profile) {
    SectionProfileOptions p = SectionProfileOptions::ForSmoothing(o.smoothing_m);
    p.bin_m = std::min(p.bin_m, o.cell_m);
    profile.emplace(samples, sum.axis.radius_m, p);
    for (WallSample& s : samples) s.value -= profile->At(s.theta);
  }
  WallSurfaceFitOptions g;
  g.cell_m = o.cell_m;
  g.smoothing_m = o.smoothing_m;
  g.robust_threshold = o.robust_threshold_m;
  const WallSurfaceFit grid(samples, sum.axis.radius_m, g);
  sum.grid_columns = grid.columns();
  sum.grid_rows = grid.rows();
  sum.points = points.size();
  sum.outliers = grid.outliers();

  // Colour per node: the mean of the points that support it most.
  std::vector<Eigen::Vector3d> colour_sum;
  std::vector<double> colour_weight;
  const auto node = [&](int i, int j) {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(grid.columns()) +
           static_cast<std::size_t>(i);
  };
  if (!colours.empty()) {
    colour_sum.assign(node(0, grid.rows()), Eigen::Vector3d::Zero());
    colour_weight.assign(colour_sum.size(), 0.0);
    const double cells = grid.columns() / (2 * M_PI);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      double x = samples[k].theta * cells;
      x -= grid.columns() * std::floor(x / grid.columns());
      const int i = static_cast<int>(std::lround(x)) % grid.columns();
      const double row = (samples[k].v - grid.NodeV(0)) / (grid.NodeV(1) - grid.NodeV(0));
      const int j = std::clamp(static_cast<int>(std::lround(row)), 0, grid.rows() - 1);
      colour_sum[node(i, j)] += sample_colours[k].cast<double>();
      colour_weight[node(i, j)] += 1;
    }
  }
  const Eigen::Isometry3d world_from_chimney = chimney_from_world.inverse();
  io::Mesh mesh;
  std::vector<int> index(node(0, grid.rows()), -1);
  for (int j = 0; j < grid.rows(); ++j)
    for (int i = 0; i < grid.columns(); ++i) {
      // Support from the node's 3 x 3 neighbourhood: sparse points still make a
      // closed surface between them, and only real gaps stay open.
      double support = 0;
      for (int dj = -1; dj <= 1; ++dj)
        if (j + dj >= 0 && j + dj < grid.rows())
          for (int di = -1; di <= 1; ++di) support += grid.Support(i + di, j + dj);
      if (support < o.min_support) continue;
      const double theta = grid.NodeTheta(i), v = grid.NodeV(j);
      const double r =
          sum.axis.RadiusAt(v) + grid.NodeValue(i, j) + (profile ? profile->At(theta) : 0.0);
      index[node(i, j)] = static_cast<int>(mesh.vertices.size());
      sum.vertex_node.emplace_back(i, j);
      mesh.vertices.push_back(
          (world_from_chimney * Eigen::Vector3d(r * std::cos(theta), r * std::sin(theta), v))
              .cast<float>());
      if (!colours.empty()) {
        const double w = colour_weight[node(i, j)];
        const Eigen::Vector3d c =
            w > 0 ? Eigen::Vector3d(colour_sum[node(i, j)] / w) : Eigen::Vector3d(128, 128, 128);
        mesh.colors.emplace_back(static_cast<std::uint8_t>(std::lround(c.x())),
                                 static_cast<std::uint8_t>(std::lround(c.y())),
                                 static_cast<std::uint8_t>(std::lround(c.z())));
      }
    }
  // Two triangles per cell whose corners all exist, facing the axis.
  for (int j = 0; j + 1 < grid.rows(); ++j)
    for (int i = 0; i < grid.columns(); ++i) {
      const int i1 = (i + 1) % grid.columns();
      const int a = index[node(i, j)], b = index[node(i1, j)];
      const int c = index[node(i, j + 1)], d = index[node(i1, j + 1)];
      if (a < 0 || b < 0 || c < 0 || d < 0) continue;
      mesh.faces.emplace_back(a, c, b);
      mesh.faces.emplace_back(b, c, d);
      sum.face_cell.emplace_back(i, j);
      sum.face_cell.emplace_back(i, j);
    }
  sum.seconds = SecondsSince(start);
  return mesh;
}

}  // namespace flue::recon
