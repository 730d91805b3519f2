#include "reconstruction/deviation.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/stopwatch.h"

namespace flue::recon {

std::string DeviationOptions::Check() const {
  if (!(smoothing_m > 0)) return "deviation smoothing length must be positive";
  if (!(robust_threshold_m > 0)) return "deviation robust threshold must be positive";
  if (robust_passes < 1) return "deviation needs at least one pass";
  if (max_cg_iterations < 1) return "deviation needs at least one CG iteration";
  if (!(cg_tolerance > 0 && cg_tolerance < 1)) return "CG tolerance must be in (0, 1)";
  if (!(grid_cell_m > 0 && grid_cell_m <= smoothing_m / 2))
    return "deviation grid cell must be positive and at most half the smoothing length";
  return {};
}

namespace {

// The graph Laplacian D - A of the mesh's edges, from OpenMesh's one-rings (so
// each edge counts once, also across the seam and at the open ends).
Eigen::SparseMatrix<double> GraphLaplacian(const io::Mesh& mesh, double* mean_edge_m) {
  using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;
  TriMesh m;
  std::vector<TriMesh::VertexHandle> handles;
  handles.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices)
    handles.push_back(m.add_vertex(TriMesh::Point(v.x(), v.y(), v.z())));
  for (const Eigen::Vector3i& f : mesh.faces)
    m.add_face(handles[f[0]], handles[f[1]], handles[f[2]]);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(7 * mesh.vertices.size());
  double edge_sum = 0;
  std::size_t edges = 0;
  for (const TriMesh::VertexHandle v : m.vertices()) {
    int degree = 0;
    for (const TriMesh::VertexHandle w : m.vv_range(v)) {
      entries.emplace_back(v.idx(), w.idx(), -1.0);
      ++degree;
      edge_sum += (mesh.vertices[v.idx()] - mesh.vertices[w.idx()]).norm();
      ++edges;
    }
    entries.emplace_back(v.idx(), v.idx(), degree);
  }
  *mean_edge_m = edges > 0 ? edge_sum / static_cast<double>(edges) : 0;
  const auto n = static_cast<Eigen::Index>(mesh.vertices.size());
  Eigen::SparseMatrix<double> laplacian(n, n);
  laplacian.setFromTriplets(entries.begin(), entries.end());
  return laplacian;
}

}  // namespace

std::vector<double> DeviationLayer(const io::Mesh& mesh, const std::vector<double>& radial_m,
                                   const DeviationOptions& o, DeviationSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (radial_m.size() != mesh.vertices.size()) {
    throw InputError("deviation layer: " + std::to_string(radial_m.size()) +
                     " radial offsets for " + std::to_string(mesh.vertices.size()) + " vertices");
  }
  if (mesh.faces.empty()) throw InputError("deviation layer: the mesh has no faces");
  DeviationSummary local;
  DeviationSummary& sum = summary != nullptr ? *summary : local;
  sum = {};
  const Eigen::SparseMatrix<double> laplacian = GraphLaplacian(mesh, &sum.mean_edge_m);
  const double mu = std::pow(o.smoothing_m / std::max(sum.mean_edge_m, 1e-9), 2);
  const auto n = static_cast<Eigen::Index>(radial_m.size());
  const Eigen::Map<const Eigen::VectorXd> r(radial_m.data(), n);
  // A vertex with weight 0 still keeps 1e-6, so a component of outliers alone
  // leaves the system positive definite.
  Eigen::VectorXd weight = Eigen::VectorXd::Ones(n), smooth = r;
  for (int pass = 0; pass < o.robust_passes; ++pass) {
    if (pass > 0) {
      sum.outliers = 0;
      for (Eigen::Index i = 0; i < n; ++i) {
        const bool outlier = std::abs(r[i] - smooth[i]) > o.robust_threshold_m;
        weight[i] = outlier ? 1e-6 : 1.0;
        sum.outliers += outlier ? 1 : 0;
      }
    }
    Eigen::SparseMatrix<double> system = mu * laplacian;
    for (Eigen::Index i = 0; i < n; ++i) system.coeffRef(i, i) += weight[i];
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
    cg.setMaxIterations(o.max_cg_iterations);
    cg.setTolerance(o.cg_tolerance);
    cg.compute(system);
    smooth = cg.solveWithGuess(weight.cwiseProduct(r), smooth);
    sum.cg_iterations += static_cast<int>(cg.iterations());
  }
  std::vector<double> deviation(radial_m.size());
  for (std::size_t i = 0; i < deviation.size(); ++i)
    deviation[i] = radial_m[i] - smooth[static_cast<Eigen::Index>(i)];
  sum.seconds = SecondsSince(start);
  return deviation;
}

std::vector<double> WallDeviation(std::vector<WallSample> samples, double radius_m,
                                  const DeviationOptions& o, DeviationSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (samples.empty()) throw InputError("wall deviation: no vertices to work on");
  DeviationSummary local;
  DeviationSummary& sum = summary != nullptr ? *summary : local;
  sum = {};
  WallSurfaceFitOptions g;
  g.cell_m = o.grid_cell_m;
  g.smoothing_m = o.smoothing_m;
  g.robust_threshold = o.robust_threshold_m;
  g.robust_passes = o.robust_passes;
  g.max_cg_iterations = o.max_cg_iterations;
  g.cg_tolerance = o.cg_tolerance;
  if (o.section_profile) {
    const SectionProfile profile(samples, radius_m,
                                 SectionProfileOptions::ForSmoothing(o.smoothing_m));
    sum.profile_bins = profile.bins();
    for (WallSample& s : samples) s.value -= profile.At(s.theta);
  }
  const WallSurfaceFit grid(samples, radius_m, g);
  sum.grid_columns = grid.columns();
  sum.grid_rows = grid.rows();
  sum.cg_iterations = grid.cg_iterations();
  sum.outliers = grid.outliers();
  std::vector<double> deviation(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k)
    deviation[k] = samples[k].value - grid.At(samples[k].theta, samples[k].v);
  sum.seconds = SecondsSince(start);
  return deviation;
}

cv::Mat TurboDeviation(const cv::Mat& deviation_mm, double range_mm) {
  if (deviation_mm.type() != CV_32FC1 || deviation_mm.empty())
    throw InputError("deviation layer must be CV_32FC1");
  if (!(range_mm > 0)) throw InputError("false-colour range must be positive");
  cv::Mat scaled(deviation_mm.size(), CV_8UC1);
  cv::Mat missing(deviation_mm.size(), CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < deviation_mm.rows; ++v) {
    const float* d = deviation_mm.ptr<float>(v);
    auto* out = scaled.ptr<uchar>(v);
    auto* hole = missing.ptr<uchar>(v);
    for (int u = 0; u < deviation_mm.cols; ++u) {
      const double x = std::isfinite(d[u]) ? (d[u] / range_mm + 1) / 2 : 0.5;
      out[u] = static_cast<uchar>(std::lround(std::clamp(x, 0.0, 1.0) * 255));
      hole[u] = std::isfinite(d[u]) ? 0 : 255;
    }
  }
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar::all(0), missing);
  return colour;
}

cv::Mat DeviationLegend(int width, double range_mm) {
  constexpr int kHeight = 40;
  cv::Mat out(kHeight, std::max(width, 240), CV_8UC3, cv::Scalar::all(255));
  const int bar_w = std::min(out.cols - 20, 400);
  cv::Mat ramp(1, bar_w, CV_8UC1);
  for (int i = 0; i < bar_w; ++i)
    ramp.at<uchar>(0, i) = static_cast<uchar>(255 * i / std::max(1, bar_w - 1));
  cv::Mat ramp_colour;
  cv::applyColorMap(ramp, ramp_colour, cv::COLORMAP_TURBO);
  cv::resize(ramp_colour, ramp_colour, cv::Size(bar_w, 12), 0, 0, cv::INTER_NEAREST);
  ramp_colour.copyTo(out(cv::Rect(10, 4, bar_w, 12)));
  const auto label = [&](const std::string& text, int x) {
    cv::putText(out, text, cv::Point(x, kHeight - 6), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0));
  };
  const std::string r = std::to_string(std::lround(range_mm));
  std::string low = "-", high = "+";
  low += r;
  low += " mm";
  high += r;
  high += " mm (deeper)";
  label(low, 10);
  label("0", 10 + bar_w / 2 - 4);
  label(high, std::max(10, 10 + bar_w - 110));
  return out;
}

cv::Mat FalseColourDeviation(const cv::Mat& deviation_mm, double range_mm) {
  const cv::Mat colour = TurboDeviation(deviation_mm, range_mm);
  const cv::Mat legend = DeviationLegend(colour.cols, range_mm);
  cv::Mat out(colour.rows + legend.rows, legend.cols, CV_8UC3, cv::Scalar::all(255));
  colour.copyTo(out(cv::Rect(0, 0, colour.cols, colour.rows)));
  legend.copyTo(out(cv::Rect(0, colour.rows, legend.cols, legend.rows)));
  return out;
}

}  // namespace flue::recon
