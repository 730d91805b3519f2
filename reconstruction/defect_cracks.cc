// Step 4 of the defect suggestions (defect_suggestions.h): cracks, thin
// linear features of the residual, by top-hat and a two-scale Hessian ridge
// filter, pieces linked through a grid of their ends, joints told apart.

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>

#include "reconstruction/defect_suggestion_parts.h"

namespace flue::recon::suggest_detail {
namespace {

// Largest eigenvalue magnitude of a bright ridge's Hessian, sigma^2-normalised,
// where the point is line-like (the other eigenvalue less than half of it), at
// the larger of two scales.
cv::Mat RidgeResponse(const cv::Mat& r) {
  cv::Mat best(r.size(), CV_32FC1, cv::Scalar(0));
  for (double s : {1.0, 2.0}) {
    cv::Mat g, dxx, dyy, dxy;
    cv::GaussianBlur(r, g, cv::Size(0, 0), s);
    cv::Sobel(g, dxx, CV_32F, 2, 0, 3);
    cv::Sobel(g, dyy, CV_32F, 0, 2, 3);
    cv::Sobel(g, dxy, CV_32F, 1, 1, 3);
    const float norm = static_cast<float>(s * s);
    for (int y = 0; y < r.rows; ++y) {
      const float *a = dxx.ptr<float>(y), *b = dyy.ptr<float>(y), *c = dxy.ptr<float>(y);
      float* o = best.ptr<float>(y);
      for (int x = 0; x < r.cols; ++x) {
        const float mean = (a[x] + b[x]) / 2, diff = (a[x] - b[x]) / 2;
        const float root = std::sqrt(diff * diff + c[x] * c[x]);
        const float low = mean - root, high = mean + root;  // low < 0 across a bright line
        if (low < 0 && std::abs(high) < 0.5f * -low) o[x] = std::max(o[x], -low * norm);
      }
    }
  }
  return best;
}

struct Piece {
  std::vector<cv::Point> pixels;
  Eigen::Vector2d centre, axis;  // principal axis, unit
  double lo = 0, hi = 0;         // extent along the axis
  Eigen::Vector2d End(bool high) const { return centre + (high ? hi : lo) * axis; }
};

Piece MakePiece(std::vector<cv::Point> pixels) {
  Piece p;
  p.pixels = std::move(pixels);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const cv::Point& q : p.pixels) mean += Eigen::Vector2d(q.x, q.y);
  mean /= static_cast<double>(p.pixels.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const cv::Point& q : p.pixels) {
    const Eigen::Vector2d d = Eigen::Vector2d(q.x, q.y) - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  p.centre = mean;
  p.axis = eig.eigenvectors().col(1);
  p.lo = 1e300;
  p.hi = -1e300;
  for (const cv::Point& q : p.pixels) {
    const double t = (Eigen::Vector2d(q.x, q.y) - mean).dot(p.axis);
    p.lo = std::min(p.lo, t);
    p.hi = std::max(p.hi, t);
  }
  return p;
}

// The most pixels of `v` within `tolerance` of one value, and that value.
std::pair<std::size_t, int> BestLine(std::vector<int> v, int tolerance) {
  std::sort(v.begin(), v.end());
  std::size_t best = 0, lo = 0;
  int at = v.empty() ? 0 : v[0];
  for (std::size_t hi = 0; hi < v.size(); ++hi) {
    while (v[hi] - v[lo] > 2 * tolerance) ++lo;
    if (hi - lo + 1 > best) {
      best = hi - lo + 1;
      at = (v[hi] + v[lo]) / 2;
    }
  }
  return {best, at};
}

// A joint repeats with the lattice: shifted up or down by one or two course
// pitches, most of its pixels land on ridge pixels of another chain. A crack
// does not repeat. Without a pitch (no courses): a joint is straight, all but
// 10 % of it within `tolerance` px of one row or column.
bool IsJoint(const std::vector<cv::Point>& pixels, int chain, const cv::Mat& labels, int pitch,
             double tolerance) {
  if (pitch > 0) {
    for (int shift : {pitch, -pitch, 2 * pitch, -2 * pitch}) {
      std::size_t hits = 0;
      for (const cv::Point& q : pixels) {
        const int y = q.y + shift;
        if (y < 0 || y >= labels.rows) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = q.x + dx;
          if (x < 0 || x >= labels.cols) continue;
          const int l = labels.at<int>(y, x);
          if (l != 0 && l != chain + 1) {
            ++hits;
            break;
          }
        }
      }
      if (2 * hits >= pixels.size()) return true;
    }
  }
  // Up to two lines (an opening's corner, a joint's end), each with a fifth of it.
  const int t = std::max(1, static_cast<int>(std::lround(tolerance)));
  std::vector<cv::Point> rest = pixels;
  for (int line = 0; line < 2 && 10 * rest.size() > pixels.size(); ++line) {
    std::vector<int> xs, ys;
    for (const cv::Point& q : rest) {
      xs.push_back(q.x);
      ys.push_back(q.y);
    }
    const auto [on_column, column] = BestLine(xs, t);
    const auto [on_row, row] = BestLine(ys, t);
    if (5 * std::max(on_column, on_row) < pixels.size()) break;
    const bool vertical = on_column >= on_row;
    std::vector<cv::Point> off;
    for (const cv::Point& q : rest)
      if (vertical ? std::abs(q.x - column) > t : std::abs(q.y - row) > t) off.push_back(q);
    rest = std::move(off);
  }
  return 10 * rest.size() <= pixels.size();
}

int Find(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i)
    i = parent[static_cast<std::size_t>(i)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
  return i;
}

// The chain's centre line: its pixels binned along its principal axis every
// `step` px, each bin's mean.
std::vector<Eigen::Vector2d> CentreLine(const std::vector<cv::Point>& pixels, double step) {
  const Piece whole = MakePiece(pixels);
  const int bins = std::max(1, static_cast<int>(std::ceil((whole.hi - whole.lo) / step)));
  std::vector<Eigen::Vector2d> sum(static_cast<std::size_t>(bins), Eigen::Vector2d::Zero());
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  for (const cv::Point& q : pixels) {
    const Eigen::Vector2d v(q.x + 0.5, q.y + 0.5);
    const double t = (v - Eigen::Vector2d(0.5, 0.5) - whole.centre).dot(whole.axis);
    const int b = std::clamp(static_cast<int>((t - whole.lo) / step), 0, bins - 1);
    sum[static_cast<std::size_t>(b)] += v;
    ++count[static_cast<std::size_t>(b)];
  }
  std::vector<Eigen::Vector2d> line;
  for (int b = 0; b < bins; ++b)
    if (count[static_cast<std::size_t>(b)] > 0)
      line.push_back(sum[static_cast<std::size_t>(b)] / count[static_cast<std::size_t>(b)]);
  return line;
}

}  // namespace

// Step 4 on the full-resolution residual `r`.
void Cracks(const cv::Mat& r, const cv::Mat& valid, int pitch, const DefectSuggestOptions& o,
            std::vector<DefectCandidate>* out, DefectBlockSummary* summary) {
  const double px_m = o.mm_per_px / 1000;
  cv::Mat filled = r.clone(), tophat;
  cv::patchNaNs(filled, 0);
  const int kernel = std::max(3, 2 * static_cast<int>(std::lround(0.007 / px_m)) + 1);
  cv::morphologyEx(filled, tophat, cv::MORPH_TOPHAT,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(kernel, kernel)));
  tophat.setTo(kNaN, ~valid);
  const double tophat_sigma = std::max(RobustSigma(tophat), 0.05);
  const cv::Mat response = RidgeResponse(filled);
  cv::Mat response_masked = response.clone();
  response_masked.setTo(kNaN, ~valid | (response <= 0));  // the noise of line-like pixels
  const double response_sigma = std::max(RobustSigma(response_masked), 1e-3);
  const double depth_threshold = std::max(o.crack_min_depth_mm, 4 * tophat_sigma);
  const cv::Mat ridge = (tophat > depth_threshold) & (response > 4 * response_sigma) & valid;
  std::vector<Piece> pieces;
  for (Region& region : Components(ridge, 5)) pieces.push_back(MakePiece(std::move(region.pixels)));
  if (summary) summary->ridge_pieces += pieces.size();
  // Pieces whose ends are near each other are one crack (a joint cuts a crack
  // into one piece per course).
  std::vector<int> parent(pieces.size());
  std::iota(parent.begin(), parent.end(), 0);
  const double link = std::max(1.0, o.crack_link_m / px_m);
  // The ends in cells of the link distance: only neighbouring cells are compared.
  std::unordered_map<std::int64_t, std::vector<std::pair<int, Eigen::Vector2d>>> cells;
  const auto key = [&](const Eigen::Vector2d& p, int dx, int dy) {
    return (static_cast<std::int64_t>(std::floor(p.x() / link)) + dx) * 1000003 +
           static_cast<std::int64_t>(std::floor(p.y() / link)) + dy;
  };
  for (std::size_t i = 0; i < pieces.size(); ++i)
    for (bool high : {false, true}) {
      const Eigen::Vector2d end = pieces[i].End(high);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy) {
          const auto near = cells.find(key(end, dx, dy));
          if (near == cells.end()) continue;
          for (const auto& [j, other] : near->second)
            if ((end - other).norm() <= link)
              parent[static_cast<std::size_t>(Find(parent, static_cast<int>(i)))] = Find(parent, j);
        }
      cells[key(end, 0, 0)].emplace_back(static_cast<int>(i), end);
    }
  std::vector<std::vector<int>> chains(pieces.size());
  for (std::size_t i = 0; i < pieces.size(); ++i)
    chains[static_cast<std::size_t>(Find(parent, static_cast<int>(i)))].push_back(
        static_cast<int>(i));
  cv::Mat labels(r.size(), CV_32SC1, cv::Scalar(0));
  for (std::size_t c = 0; c < chains.size(); ++c)
    for (int i : chains[c])
      for (const cv::Point& q : pieces[static_cast<std::size_t>(i)].pixels)
        labels.at<int>(q) = static_cast<int>(c) + 1;
  for (std::size_t chain_index = 0; chain_index < chains.size(); ++chain_index) {
    const std::vector<int>& chain = chains[chain_index];
    if (chain.empty()) continue;
    std::vector<cv::Point> pixels;
    for (int i : chain)
      pixels.insert(pixels.end(), pieces[static_cast<std::size_t>(i)].pixels.begin(),
                    pieces[static_cast<std::size_t>(i)].pixels.end());
    const Piece whole = MakePiece(pixels);
    const double length_m = (whole.hi - whole.lo + 1) * px_m;
    if (length_m < o.crack_min_length_m) continue;
    if (IsJoint(pixels, static_cast<int>(chain_index), labels, pitch, o.joint_straight_m / px_m)) {
      if (summary) ++summary->joint_pieces;
      continue;
    }
    std::vector<float> depths;
    for (const cv::Point& q : pixels) {
      const float v = tophat.at<float>(q);
      if (std::isfinite(v)) depths.push_back(v);
    }
    DefectCandidate c;
    c.category = "crack";
    c.polyline = true;
    c.depth_mm = Median(&depths);
    c.sigmas = c.depth_mm / tophat_sigma;
    c.length_m = length_m;
    c.score = Score(c.sigmas, length_m);
    c.shape = CentreLine(pixels, 0.01 / px_m);
    c.box = cv::boundingRect(pixels);
    out->push_back(std::move(c));
  }
}

}  // namespace flue::recon::suggest_detail
