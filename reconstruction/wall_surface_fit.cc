#include "reconstruction/wall_surface_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <thread>
#include <type_traits>
#include <utility>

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
  if (!(assembled_node_limit >= 1000)) return "assembled node limit must be at least 1000";
  if (fine_cg_iterations < 0) return "fine CG iterations must not be negative";
  if (!(fine_cg_tolerance > 0 && fine_cg_tolerance < 1))
    return "fine CG tolerance must be in (0, 1)";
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
  if (static_cast<double>(columns_) * rows_ > o.assembled_node_limit) {
    SolveCoarseToFine(samples, radius_m, o);
  } else {
    SolveAssembled(samples, o);
  }
}

void WallSurfaceFit::SolveAssembled(const std::vector<WallSample>& samples,
                                    const WallSurfaceFitOptions& o) {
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
  std::vector<char> weight(samples.size(), 1);  // 0 or 1
  Eigen::VectorXd s = Eigen::VectorXd::Zero(nodes);
  values_.assign(static_cast<std::size_t>(nodes), 0.0);
  for (int pass = 0; pass < o.robust_passes; ++pass) {
    if (pass > 0) MarkOutliers(samples, o.robust_threshold, weight);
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

namespace {

// Rows [0, rows) split over the machine's threads: fn(first, last), or
// fn(piece, first, last) with the piece's index.
int RowPieces(int rows) {
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, std::min(8, rows));
}

template <typename Fn>
void ParallelRows(int rows, const Fn& fn) {
  const int pieces = RowPieces(rows);
  const auto run = [&](int t) {
    if constexpr (std::is_invocable_v<Fn, int, int, int>) {
      fn(t, rows * t / pieces, rows * (t + 1) / pieces);
    } else {
      fn(rows * t / pieces, rows * (t + 1) / pieces);
    }
  };
  if (pieces == 1) {
    run(0);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < pieces; ++t) pool.emplace_back(run, t);
  for (std::thread& th : pool) th.join();
}

// The sums of fn(first, last) -> {a, b} over ParallelRows' pieces, added in
// piece order, so that a run gives the same bits every time.
template <typename Fn>
std::pair<double, double> ParallelSums(int rows, const Fn& fn) {
  std::vector<std::pair<double, double>> part(static_cast<std::size_t>(RowPieces(rows)));
  ParallelRows(rows, [&](int t, int first, int last) {
    part[static_cast<std::size_t>(t)] = fn(first, last);
  });
  std::pair<double, double> total{0, 0};
  for (const auto& [a, b] : part) {
    total.first += a;
    total.second += b;
  }
  return total;
}

}  // namespace

// A grid too large to assemble (a dense wall at 5 mm: millions of nodes, the
// triplets alone several GB): a fit on cells `factor` times coarser first
// (assembled), interpolated onto this grid as the start, then conjugate
// gradients on this grid without a matrix. Each cell keeps the 4 x 4 block
// sum_k w_k b_k b_k^T of its samples (10 floats, symmetric), and A x is
// gathered node by node from the blocks of its four cells and the Laplacian's
// stencil, rows split over threads. Only nodes within two cells of a sample
// are solved; the others keep the coarse fit's value (nothing meshes them).
// This is cascadic multigrid: the coarse fit carries the smooth part, which
// plain CG on the fine grid would need thousands of iterations for, and CG
// takes out the fine part in `fine_cg_iterations` or fewer.
void WallSurfaceFit::SolveCoarseToFine(const std::vector<WallSample>& samples, double radius_m,
                                       const WallSurfaceFitOptions& o) {
  const std::size_t nodes = static_cast<std::size_t>(columns_) * static_cast<std::size_t>(rows_);
  WallSurfaceFitOptions coarse_options = o;
  // The coarse grid at an eighth of the limit: on the demo's dense wall (6.3M
  // nodes, 3 cm coarse cells) the coarse fit took 1.6 s, against 3.9 s at half
  // the limit, and the fine passes' iterations stayed the same.
  const double factor =
      std::ceil(std::sqrt(static_cast<double>(nodes) / (o.assembled_node_limit / 8)));
  coarse_options.cell_m = o.cell_m * std::max(2.0, factor);
  const WallSurfaceFit coarse(samples, radius_m, coarse_options);
  cg_iterations_ = coarse.cg_iterations();
  values_.assign(nodes, 0.0);
  ParallelRows(rows_, [&](int first, int last) {
    for (int j = first; j < last; ++j)
      for (int i = 0; i < columns_; ++i) values_[Node(i, j)] = coarse.At(NodeTheta(i), NodeV(j));
  });

  struct SampleCorners {
    std::uint32_t cell = 0;  // its lower-left node
    float b[4] = {0, 0, 0, 0};
  };
  std::vector<SampleCorners> corners(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    std::size_t node[4];
    double b[4];
    Corners(samples[k].theta, samples[k].v, node, b);
    corners[k].cell = static_cast<std::uint32_t>(node[0]);
    for (int p = 0; p < 4; ++p) corners[k].b[p] = static_cast<float>(b[p]);
  }
  const double mu = std::pow(o.smoothing_m / o.cell_m, 2) * static_cast<double>(samples.size()) /
                    static_cast<double>(nodes);
  // Block entry (p, q), p <= q, of the symmetric 4 x 4 block.
  constexpr int kEntry[4][4] = {{0, 1, 2, 3}, {1, 4, 5, 6}, {2, 5, 7, 8}, {3, 6, 8, 9}};
  std::vector<char> weight(samples.size(), 1);
  std::vector<std::int32_t> block_of(nodes);
  std::vector<std::array<float, 10>> blocks;
  std::vector<double> rhs(nodes), diagonal(nodes), r(nodes), z(nodes), p(nodes), q(nodes);
  std::vector<char> active(nodes);
  const std::size_t stride = static_cast<std::size_t>(columns_);
  // Node n = (i, j)'s neighbours without a modulo (the seam wraps): its four
  // cells' blocks and corners, in the order of kEntry's rows. Cell (i, j) has n
  // as corner 0, (i - 1, j) as 1, (i, j - 1) as 2, (i - 1, j - 1) as 3.
  struct Around {
    std::size_t left, right;
    std::int32_t block[4];
    std::size_t corner[4][4];
  };
  const auto around = [&](int i, int j) {
    Around a{};
    const std::size_t row = static_cast<std::size_t>(j) * stride;
    const std::size_t ui = static_cast<std::size_t>(i);
    const std::size_t il = i == 0 ? stride - 1 : ui - 1, ir = ui + 1 == stride ? 0 : ui + 1;
    a.left = row + il;
    a.right = row + ir;
    const std::size_t n = row + ui;
    for (int c = 0; c < 4; ++c) a.block[c] = -1;
    if (j + 1 < rows_) {
      a.block[0] = block_of[n];
      a.block[1] = block_of[row + il];
      const std::size_t c0[4] = {n, row + ir, n + stride, row + ir + stride};
      const std::size_t c1[4] = {row + il, n, row + il + stride, n + stride};
      std::copy(c0, c0 + 4, a.corner[0]);
      std::copy(c1, c1 + 4, a.corner[1]);
    }
    if (j > 0) {
      a.block[2] = block_of[n - stride];
      a.block[3] = block_of[row - stride + il];
      const std::size_t c2[4] = {n - stride, row - stride + ir, n, row + ir};
      const std::size_t c3[4] = {row - stride + il, n - stride, row + il, n};
      std::copy(c2, c2 + 4, a.corner[2]);
      std::copy(c3, c3 + 4, a.corner[3]);
    }
    return a;
  };
  // y = A x over rows [first, last).
  const auto multiply = [&](const std::vector<double>& x, std::vector<double>& y, int first,
                            int last) {
    for (int j = first; j < last; ++j)
      for (int i = 0; i < columns_; ++i) {
        const std::size_t n = static_cast<std::size_t>(j) * stride + static_cast<std::size_t>(i);
        if (!active[n]) continue;  // not solved: its row of A is never read
        const Around a = around(i, j);
        double lap = 2 * x[n] - x[a.left] - x[a.right];
        if (j > 0) lap += x[n] - x[n - stride];
        if (j + 1 < rows_) lap += x[n] - x[n + stride];
        double sum = mu * lap + 1e-9 * x[n];
        for (int c = 0; c < 4; ++c) {
          if (a.block[c] < 0) continue;
          const std::array<float, 10>& b = blocks[static_cast<std::size_t>(a.block[c])];
          for (int k = 0; k < 4; ++k) sum += b[kEntry[c][k]] * x[a.corner[c][k]];
        }
        y[n] = sum;
      }
  };
  for (int pass = 0; pass < o.robust_passes; ++pass) {
    if (pass > 0) MarkOutliers(samples, o.robust_threshold, weight);
    // The blocks in node order, so that A x reads them in sequence.
    std::fill(block_of.begin(), block_of.end(), -1);
    for (std::size_t k = 0; k < samples.size(); ++k)
      if (weight[k]) block_of[corners[k].cell] = 0;
    std::int32_t used = 0;
    for (std::int32_t& b : block_of)
      if (b == 0)
        b = used++;
      else
        b = -1;
    blocks.assign(static_cast<std::size_t>(used), {});
    std::fill(rhs.begin(), rhs.end(), 0.0);
    support_.assign(nodes, 0.0);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const SampleCorners& s = corners[k];
      const int ci = static_cast<int>(s.cell % static_cast<std::size_t>(columns_));
      const std::size_t corner[4] = {
          s.cell, Node(ci + 1, static_cast<int>(s.cell / columns_)),
          s.cell + static_cast<std::size_t>(columns_),
          Node(ci + 1, static_cast<int>(s.cell / columns_)) + static_cast<std::size_t>(columns_)};
      if (!weight[k]) continue;  // as in the assembled solve: outliers give no support
      for (int a = 0; a < 4; ++a) support_[corner[a]] += s.b[a];
      std::array<float, 10>& a = blocks[static_cast<std::size_t>(block_of[s.cell])];
      for (int u = 0; u < 4; ++u) {
        rhs[corner[u]] += s.b[u] * samples[k].value;
        for (int v = u; v < 4; ++v) a[kEntry[u][v]] += s.b[u] * s.b[v];
      }
    }
    // Solved: nodes within two cells of support.
    std::vector<char> near(nodes, 0);
    ParallelRows(rows_, [&](int first, int last) {
      for (int j = first; j < last; ++j)
        for (int i = 0; i < columns_; ++i)
          if (support_[static_cast<std::size_t>(j) * stride + static_cast<std::size_t>(i)] > 0)
            for (int di = -2; di <= 2; ++di) near[Node(i + di, j)] = 1;
    });
    ParallelRows(rows_, [&](int first, int last) {
      for (int j = first; j < last; ++j)
        for (std::size_t i = 0; i < stride; ++i) {
          bool any = false;
          for (int dj = std::max(0, j - 2); dj <= std::min(rows_ - 1, j + 2) && !any; ++dj)
            any = near[static_cast<std::size_t>(dj) * stride + i] != 0;
          active[static_cast<std::size_t>(j) * stride + i] = any ? 1 : 0;
        }
    });
    // Jacobi preconditioner: A's diagonal.
    ParallelRows(rows_, [&](int first, int last) {
      for (int j = first; j < last; ++j)
        for (int i = 0; i < columns_; ++i) {
          const std::size_t n = static_cast<std::size_t>(j) * stride + static_cast<std::size_t>(i);
          double d = mu * (2 + (j > 0 ? 1 : 0) + (j + 1 < rows_ ? 1 : 0)) + 1e-9;
          const Around a = around(i, j);
          for (int c = 0; c < 4; ++c)
            if (a.block[c] >= 0) d += blocks[static_cast<std::size_t>(a.block[c])][kEntry[c][c]];
          diagonal[n] = active[n] ? 1 / d : 0.0;
        }
    });
    // r = b - A x, masked; z = M^-1 r; p = z.
    ParallelRows(rows_, [&](int first, int last) { multiply(values_, q, first, last); });
    double rz = 0, bb = 0;
    for (std::size_t n = 0; n < nodes; ++n) {
      r[n] = active[n] ? rhs[n] - q[n] : 0.0;
      z[n] = diagonal[n] * r[n];
      p[n] = z[n];
      rz += r[n] * z[n];
      bb += active[n] ? rhs[n] * rhs[n] : 0.0;
    }
    const double stop = o.fine_cg_tolerance * o.fine_cg_tolerance * bb;
    // Node range of rows [first, last).
    const auto span = [&](int first, int last) {
      return std::make_pair(static_cast<std::size_t>(first) * stride,
                            static_cast<std::size_t>(last) * stride);
    };
    double rr = ParallelSums(rows_, [&](int first, int last) {
                  double sum = 0;
                  for (auto [n, end] = span(first, last); n < end; ++n) sum += r[n] * r[n];
                  return std::make_pair(sum, 0.0);
                }).first;
    for (int it = 0; it < o.fine_cg_iterations; ++it) {
      if (rr <= stop || rz <= 0) break;
      const double pq = ParallelSums(rows_, [&](int first, int last) {
                          multiply(p, q, first, last);
                          double sum = 0;
                          for (auto [n, end] = span(first, last); n < end; ++n)
                            sum += active[n] ? p[n] * q[n] : 0.0;
                          return std::make_pair(sum, 0.0);
                        }).first;
      if (!(pq > 0)) break;
      const double alpha = rz / pq;
      const auto [rz_next, rr_next] = ParallelSums(rows_, [&](int first, int last) {
        double a = 0, b = 0;
        for (auto [n, end] = span(first, last); n < end; ++n) {
          if (!active[n]) continue;
          values_[n] += alpha * p[n];
          r[n] -= alpha * q[n];
          z[n] = diagonal[n] * r[n];
          a += r[n] * z[n];
          b += r[n] * r[n];
        }
        return std::make_pair(a, b);
      });
      const double beta = rz_next / rz;
      rz = rz_next;
      rr = rr_next;
      ParallelRows(rows_, [&](int first, int last) {
        for (auto [n, end] = span(first, last); n < end; ++n) p[n] = z[n] + beta * p[n];
      });
      ++cg_iterations_;
    }
  }
}

void WallSurfaceFit::MarkOutliers(const std::vector<WallSample>& samples, double threshold,
                                  std::vector<char>& weight) {
  outliers_ = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const bool outlier =
        std::abs(samples[k].value - At(samples[k].theta, samples[k].v)) > threshold;
    weight[k] = outlier ? 0 : 1;
    outliers_ += outlier ? 1 : 0;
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
