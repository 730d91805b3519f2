#include "reconstruction/wall_surface_fit.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include "io/error.h"

namespace flue::recon {

std::string WallSurfaceFitOptions::Check() const {
  if (!(cell_m > 0)) return "wall grid cell must be positive";
  if (!(smoothing_m > 0)) return "smoothing length must be positive";
  if (!(robust_threshold > 0)) return "robust threshold must be positive";
  if (robust_passes < 1) return "at least one pass";
  if (max_cg_iterations < 1) return "at least one CG iteration";
  if (!(cg_tolerance > 0 && cg_tolerance < 1)) return "CG tolerance must be in (0, 1)";
  return {};
}

std::size_t WallSurfaceFit::Node(int column, int row) const {
  return static_cast<std::size_t>(row) * static_cast<std::size_t>(columns_) +
         static_cast<std::size_t>(((column % columns_) + columns_) % columns_);
}

void WallSurfaceFit::Corners(double theta, double v, std::size_t node[4], double weight[4]) const {
  double x = theta / (2 * M_PI) * columns_;
  x -= columns_ * std::floor(x / columns_);
  const double y = std::clamp((v - v_min_) / row_m_, 0.0, rows_ - 1.0 - 1e-9);
  const int i = static_cast<int>(std::floor(x)), j = static_cast<int>(std::floor(y));
  const double fx = x - i, fy = y - j;
  node[0] = Node(i, j);
  node[1] = Node(i + 1, j);
  node[2] = Node(i, j + 1);
  node[3] = Node(i + 1, j + 1);
  weight[0] = (1 - fx) * (1 - fy);
  weight[1] = fx * (1 - fy);
  weight[2] = (1 - fx) * fy;
  weight[3] = fx * fy;
}

WallSurfaceFit::WallSurfaceFit(const std::vector<WallSample>& samples, double radius_m,
                               const WallSurfaceFitOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (samples.empty()) throw InputError("wall grid: no samples");
  if (!(radius_m > 0)) throw InputError("wall grid: radius must be positive");
  double v_max = samples[0].v;
  v_min_ = v_max;
  for (const WallSample& s : samples) {
    v_min_ = std::min(v_min_, s.v);
    v_max = std::max(v_max, s.v);
  }
  columns_ = std::max(3, static_cast<int>(std::lround(2 * M_PI * radius_m / o.cell_m)));
  rows_ = std::max(2, static_cast<int>(std::ceil((v_max - v_min_) / o.cell_m)) + 1);
  row_m_ = std::max(v_max - v_min_, 1e-9) / (rows_ - 1);
  const auto nodes = static_cast<Eigen::Index>(columns_) * rows_;
  // The smoothing weight per node: (length / cell)^2 times the samples a node
  // gets, so the cut-off does not depend on the samples' density.
  const double mu = std::pow(o.smoothing_m / o.cell_m, 2) * static_cast<double>(samples.size()) /
                    static_cast<double>(nodes);
  std::vector<Eigen::Triplet<double>> smoothness;
  for (int j = 0; j < rows_; ++j)
    for (int i = 0; i < columns_; ++i) {
      const auto a = static_cast<Eigen::Index>(Node(i, j));
      const auto link = [&](std::size_t other) {
        const auto b = static_cast<Eigen::Index>(other);
        smoothness.emplace_back(a, a, mu);
        smoothness.emplace_back(b, b, mu);
        smoothness.emplace_back(a, b, -mu);
        smoothness.emplace_back(b, a, -mu);
      };
      link(Node(i + 1, j));
      if (j + 1 < rows_) link(Node(i, j + 1));
      smoothness.emplace_back(a, a, 1e-9);  // nodes no sample reaches stay defined
    }
  std::vector<double> weight(samples.size(), 1.0);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(nodes);
  values_.assign(static_cast<std::size_t>(nodes), 0.0);
  for (int pass = 0; pass < o.robust_passes; ++pass) {
    if (pass > 0) {
      outliers_ = 0;
      for (std::size_t k = 0; k < samples.size(); ++k) {
        const bool outlier =
            std::abs(samples[k].value - At(samples[k].theta, samples[k].v)) > o.robust_threshold;
        weight[k] = outlier ? 0.0 : 1.0;
        outliers_ += outlier ? 1 : 0;
      }
    }
    // Normal equations of sum_k w_k (B_k s - value_k)^2 + s^T (mu L) s. Each
    // sample touches its cell's four nodes: the 4 x 4 blocks are summed per cell
    // first, so the triplets stay a few per node, not 16 per sample (10M samples
    // would be 4 GB of them).
    std::vector<std::array<double, 16>> block(static_cast<std::size_t>(nodes));
    std::vector<std::array<std::size_t, 4>> cell(static_cast<std::size_t>(nodes));
    std::vector<char> used(static_cast<std::size_t>(nodes), 0);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nodes);
    support_.assign(static_cast<std::size_t>(nodes), 0.0);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      if (weight[k] == 0) continue;
      std::size_t node[4];
      double b[4];
      Corners(samples[k].theta, samples[k].v, node, b);
      if (!used[node[0]]) {
        used[node[0]] = 1;
        block[node[0]].fill(0.0);
        cell[node[0]] = {node[0], node[1], node[2], node[3]};
      }
      std::array<double, 16>& a = block[node[0]];
      for (int p = 0; p < 4; ++p) {
        support_[node[p]] += b[p];
        rhs[static_cast<Eigen::Index>(node[p])] += weight[k] * b[p] * samples[k].value;
        for (int q = 0; q < 4; ++q) a[4 * p + q] += weight[k] * b[p] * b[q];
      }
    }
    std::vector<Eigen::Triplet<double>> entries = smoothness;
    for (std::size_t c = 0; c < block.size(); ++c) {
      if (!used[c]) continue;
      for (int p = 0; p < 4; ++p)
        for (int q = 0; q < 4; ++q)
          entries.emplace_back(static_cast<Eigen::Index>(cell[c][p]),
                               static_cast<Eigen::Index>(cell[c][q]), block[c][4 * p + q]);
    }
    Eigen::SparseMatrix<double> system(nodes, nodes);
    system.setFromTriplets(entries.begin(), entries.end());
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
    cg.setMaxIterations(o.max_cg_iterations);
    cg.setTolerance(o.cg_tolerance);
    cg.compute(system);
    s = cg.solveWithGuess(rhs, s);
    cg_iterations_ += static_cast<int>(cg.iterations());
    for (Eigen::Index i = 0; i < nodes; ++i) values_[static_cast<std::size_t>(i)] = s[i];
  }
}

double WallSurfaceFit::At(double theta, double v) const {
  std::size_t node[4];
  double b[4];
  Corners(theta, v, node, b);
  return b[0] * values_[node[0]] + b[1] * values_[node[1]] + b[2] * values_[node[2]] +
         b[3] * values_[node[3]];
}

double WallSurfaceFit::Support(int column, int row) const { return support_[Node(column, row)]; }
double WallSurfaceFit::NodeValue(int column, int row) const { return values_[Node(column, row)]; }
double WallSurfaceFit::NodeTheta(int column) const { return 2 * M_PI * column / columns_; }
double WallSurfaceFit::NodeV(int row) const { return v_min_ + row * row_m_; }

namespace {

// The section's profile: per bin of theta, the lower quartile of the values
// over the whole height (the wall's face: joints, cracks and pockets lie
// deeper, so up to 3/4 of a bin's height may be those, where a median would
// flip between faces and joints where vertical joints line up); empty bins
// interpolated from their neighbours (periodic). A polygon's corner or an
// ovality covers all of a bin's height.
std::vector<double> ProfileBins(const std::vector<WallSample>& samples, int bins) {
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

}  // namespace

SectionProfile::SectionProfile(const std::vector<WallSample>& samples, double radius_m,
                               const SectionProfileOptions& o) {
  if (!(radius_m > 0) || !(o.bin_m > 0) || samples.empty())
    throw InputError("section profile: needs samples, a radius and a bin length");
  const int bins = std::max(8, static_cast<int>(std::lround(2 * M_PI * radius_m / o.bin_m)));
  detail_ = ProfileDetail(ProfileBins(samples, bins), o.window_m / o.bin_m, o.threshold);
}

double SectionProfile::At(double theta) const {
  const std::vector<double>& profile = detail_;
  const int bins = static_cast<int>(profile.size());
  double x = theta / (2 * M_PI);
  x = (x - std::floor(x)) * bins - 0.5;  // bin centres at (b + 0.5) / bins
  const int b = static_cast<int>(std::floor(x));
  const double f = x - b;
  return (1 - f) * profile[((b % bins) + bins) % bins] +
         f * profile[((b + 1) % bins + bins) % bins];
}

}  // namespace flue::recon
