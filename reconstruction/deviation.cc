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
  if (!(profile_bin_m >= 0)) return "deviation profile bin must be 0 (off) or positive";
  if (!(profile_threshold_m >= 0)) return "deviation profile threshold must not be negative";
  return {};
}

namespace {

// The section's profile: per bin of theta, the lower quartile of the values
// over the whole height (the wall's face: joints, cracks and pockets lie
// deeper, so up to 3/4 of a bin's height may be those, where a median would
// flip between faces and joints where vertical joints line up); empty bins
// interpolated from their neighbours (periodic). A polygon's corner or an
// ovality covers all of a bin's height.
std::vector<double> SectionProfile(const std::vector<WallSample>& samples, int bins) {
  std::vector<int> bin_of(samples.size());
  std::vector<std::size_t> start(static_cast<std::size_t>(bins) + 1, 0);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    double x = samples[k].theta / (2 * M_PI);
    x -= std::floor(x);
    bin_of[k] = std::min(bins - 1, static_cast<int>(x * bins));
    ++start[static_cast<std::size_t>(bin_of[k]) + 1];
  }
  for (int b = 0; b < bins; ++b) start[b + 1] += start[b];
  std::vector<double> sorted(samples.size());
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < samples.size(); ++k)
    sorted[fill[static_cast<std::size_t>(bin_of[k])]++] = samples[k].value;
  std::vector<double> profile(static_cast<std::size_t>(bins), 0.0);
  std::vector<char> known(static_cast<std::size_t>(bins), 0);
  for (int b = 0; b < bins; ++b) {
    const auto first = sorted.begin() + static_cast<long>(start[b]);
    const auto last = sorted.begin() + static_cast<long>(start[b + 1]);
    if (first == last) continue;
    const auto lower = first + (last - first) / 4;
    std::nth_element(first, lower, last);
    profile[b] = *lower;
    known[b] = 1;
  }
  // Empty bins: linear between the nearest known bins either side.
  int any = -1;
  for (int b = 0; b < bins && any < 0; ++b)
    if (known[b]) any = b;
  if (any < 0) return profile;
  for (int b = 0; b < bins; ++b) {
    if (known[b]) continue;
    int lo = b, hi = b, dl = 0, dh = 0;
    while (!known[(lo + bins) % bins]) --lo, ++dl;
    while (!known[hi % bins]) ++hi, ++dh;
    const double a = profile[(lo + bins) % bins], c = profile[hi % bins];
    profile[b] = a + (c - a) * dl / (dl + dh);
  }
  return profile;
}

// What of the profile the smooth wall cannot follow: the profile minus its
// moving median over `window` bins averaged twice over as many (a triangle),
// shrunk by `threshold` towards 0. A polygon's corner departs by centimetres
// and stays; a ladder's rails (a bin or two) do not pull the median; the
// bins' own noise (a few bricks' faces per bin on a short section) is below
// the threshold and leaves nothing, so a round chimney's layer is unchanged.
std::vector<double> ProfileDetail(const std::vector<double>& profile, double window,
                                  double threshold) {
  const int bins = static_cast<int>(profile.size());
  const int half = std::max(1, static_cast<int>(std::lround(window / 2)));
  const auto average = [&](const std::vector<double>& in) {
    std::vector<double> out(in.size(), 0.0);
    for (int b = 0; b < bins; ++b) {
      double sum = 0;
      for (int k = -half; k <= half; ++k)
        sum += in[static_cast<std::size_t>(((b + k) % bins + bins) % bins)];
      out[static_cast<std::size_t>(b)] = sum / (2 * half + 1);
    }
    return out;
  };
  // A moving median first, so that a ladder's rails (a bin or two) do not
  // pull the smooth profile around them.
  std::vector<double> median(profile.size());
  std::vector<double> window_values(static_cast<std::size_t>(2 * half + 1));
  for (int b = 0; b < bins; ++b) {
    for (int k = -half; k <= half; ++k)
      window_values[static_cast<std::size_t>(k + half)] =
          profile[static_cast<std::size_t>(((b + k) % bins + bins) % bins)];
    std::nth_element(window_values.begin(), window_values.begin() + half, window_values.end());
    median[static_cast<std::size_t>(b)] = window_values[static_cast<std::size_t>(half)];
  }
  const std::vector<double> smooth = average(average(median));
  std::vector<double> detail(profile.size());
  for (std::size_t b = 0; b < profile.size(); ++b) {
    const double d = profile[b] - smooth[b];
    detail[b] = std::copysign(std::max(std::abs(d) - threshold, 0.0), d);
  }
  return detail;
}

double ProfileAt(const std::vector<double>& profile, double theta) {
  const int bins = static_cast<int>(profile.size());
  double x = theta / (2 * M_PI);
  x = (x - std::floor(x)) * bins - 0.5;  // bin centres at (b + 0.5) / bins
  const int b = static_cast<int>(std::floor(x));
  const double f = x - b;
  return (1 - f) * profile[((b % bins) + bins) % bins] +
         f * profile[((b + 1) % bins + bins) % bins];
}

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

std::vector<double> WallDeviation(const std::vector<WallSample>& samples, double radius_m,
                                  const DeviationOptions& o, DeviationSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (samples.empty()) throw InputError("wall deviation: no vertices to work on");
  DeviationSummary local;
  DeviationSummary& sum = summary != nullptr ? *summary : local;
  sum = {};
  WallGridOptions g;
  g.cell_m = o.grid_cell_m;
  g.smoothing_m = o.smoothing_m;
  g.robust_threshold = o.robust_threshold_m;
  g.robust_passes = o.robust_passes;
  g.max_cg_iterations = o.max_cg_iterations;
  g.cg_tolerance = o.cg_tolerance;
  std::vector<double> profile;
  std::vector<WallSample> flattened;
  if (o.profile_bin_m > 0) {
    const int bins =
        std::max(8, static_cast<int>(std::lround(2 * M_PI * radius_m / o.profile_bin_m)));
    profile = ProfileDetail(SectionProfile(samples, bins), 3 * o.smoothing_m / o.profile_bin_m,
                            o.profile_threshold_m);
    sum.profile_bins = bins;
    flattened = samples;
    for (WallSample& f : flattened) f.value -= ProfileAt(profile, f.theta);
  }
  const std::vector<WallSample>& input = profile.empty() ? samples : flattened;
  const WallGrid grid(input, radius_m, g);
  sum.grid_columns = grid.columns();
  sum.grid_rows = grid.rows();
  sum.cg_iterations = grid.cg_iterations();
  sum.outliers = grid.outliers();
  std::vector<double> deviation(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k)
    deviation[k] = input[k].value - grid.At(input[k].theta, input[k].v);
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
