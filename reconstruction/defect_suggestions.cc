#include "reconstruction/defect_suggestions.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "reconstruction/defect_suggestion_parts.h"

namespace flue::recon {
namespace suggest_detail {

// 1.4826 MAD of the finite values, every `step`th sampled (a robust sigma).
double RobustSigma(const cv::Mat& m, int step) {
  std::vector<float> v;
  v.reserve(m.total() / static_cast<std::size_t>(step) + 1);
  const float* p = m.ptr<float>();
  for (std::size_t i = 0; i < m.total(); i += static_cast<std::size_t>(step))
    if (std::isfinite(p[i])) v.push_back(p[i]);
  if (v.size() < 10) return 0;
  auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  const float median = *mid;
  for (float& x : v) x = std::abs(x - median);
  std::nth_element(v.begin(), mid, v.end());
  return 1.4826 * *mid;
}
float Median(std::vector<float>* v) {  // NaN for none
  if (v->empty()) return kNaN;
  auto mid = v->begin() + static_cast<long>(v->size() / 2);
  std::nth_element(v->begin(), mid, v->end());
  return *mid;
}
std::vector<Region> Components(const cv::Mat& mask, int min_pixels) {
  cv::Mat labels;
  const int n = cv::connectedComponents(mask, labels, 8, CV_32S);
  std::vector<Region> regions(static_cast<std::size_t>(std::max(0, n)));
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (l[x] > 0) regions[static_cast<std::size_t>(l[x])].pixels.emplace_back(x, y);
  }
  std::vector<Region> out;
  for (Region& r : regions) {
    if (static_cast<int>(r.pixels.size()) < std::max(1, min_pixels)) continue;
    r.box = cv::boundingRect(r.pixels);
    out.push_back(std::move(r));
  }
  return out;
}
double Score(double sigmas, double size_m) { return sigmas * std::log2(2 + size_m / 0.01); }

}  // namespace suggest_detail

namespace {

using namespace suggest_detail;

// The mean of the finite values in each f x f cell (NaN where fewer than half are finite).
cv::Mat CoarseMean(const cv::Mat& m, int f) {
  const cv::Size size((m.cols + f - 1) / f, (m.rows + f - 1) / f);
  cv::Mat sum(size, CV_64FC1, cv::Scalar(0)), count(size, CV_32SC1, cv::Scalar(0));
  for (int y = 0; y < m.rows; ++y) {
    const float* row = m.ptr<float>(y);
    double* s = sum.ptr<double>(y / f);
    int* c = count.ptr<int>(y / f);
    for (int x = 0; x < m.cols; ++x)
      if (std::isfinite(row[x])) {
        s[x / f] += row[x];
        ++c[x / f];
      }
  }
  cv::Mat out(size, CV_32FC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const int n = count.at<int>(y, x);
      out.at<float>(y, x) = 2 * n >= f * f ? static_cast<float>(sum.at<double>(y, x) / n) : kNaN;
    }
  return out;
}

// 5 x 5 median with NaN kept out: cv::medianBlur on the values with NaN as 0
// (the layer's level), NaN put back.
cv::Mat NanMedian5(const cv::Mat& m) {
  cv::Mat filled = m.clone(), out;
  cv::patchNaNs(filled, 0);
  cv::medianBlur(filled, out, 5);
  out.setTo(kNaN, m != m);
  return out;
}

cv::Mat Dilated(const cv::Mat& mask, int radius_px) {
  if (radius_px <= 0) return mask.clone();
  cv::Mat out;
  cv::dilate(
      mask, out,
      cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius_px + 1, 2 * radius_px + 1)));
  return out;
}

// The q-quantile of the values (q in [0, 1]); NaN for none.
float Quantile(std::vector<float>* v, double q) {
  if (v->empty()) return kNaN;
  auto at = v->begin() + static_cast<long>(q * static_cast<double>(v->size() - 1));
  std::nth_element(v->begin(), at, v->end());
  return *at;
}

// Step 2: each row less its `quantile` over windows of `window` px, interpolated
// linearly between the windows' centres. A low quantile is the face level where
// recesses (joints, defects) cover most of a window, up to 1 - quantile of it.
cv::Mat WithoutRowLevel(const cv::Mat& d, int window, double quantile) {
  const int half = std::max(1, window / 2);
  const int centres = d.cols / half + 1;
  cv::Mat out(d.size(), CV_32FC1);
  std::vector<float> level(static_cast<std::size_t>(centres)), values;
  for (int y = 0; y < d.rows; ++y) {
    const float* row = d.ptr<float>(y);
    for (int k = 0; k < centres; ++k) {
      values.clear();
      const int lo = std::max(0, k * half - half), hi = std::min(d.cols, k * half + half);
      for (int x = lo; x < hi; ++x)
        if (std::isfinite(row[x])) values.push_back(row[x]);
      level[static_cast<std::size_t>(k)] = 4 * values.size() >= static_cast<std::size_t>(hi - lo)
                                               ? Quantile(&values, quantile)
                                               : kNaN;
    }
    float* o = out.ptr<float>(y);
    for (int x = 0; x < d.cols; ++x) {
      const int k = std::min(x / half, centres - 1);
      const int k1 = std::min(k + 1, centres - 1);
      const float a = level[static_cast<std::size_t>(k)], b = level[static_cast<std::size_t>(k1)];
      const float t = static_cast<float>(x - k * half) / static_cast<float>(half);
      float base = kNaN;
      if (std::isfinite(a) && std::isfinite(b)) {
        base = a + t * (b - a);
      } else if (std::isfinite(a)) {
        base = a;
      } else if (std::isfinite(b)) {
        base = b;
      }
      o[x] = row[x] - base;  // NaN where either is
    }
  }
  return out;
}

// Each column less its level over windows of `window` px up the wall: what
// varies round the chimney and is the same up it (a polygonal section's
// panels, which the deviation layer's smoothing leaves).
cv::Mat WithoutColumnLevel(const cv::Mat& d, int window, double quantile) {
  cv::Mat transposed, out;
  cv::transpose(d, transposed);
  cv::transpose(WithoutRowLevel(transposed, window, quantile), out);
  return out;
}

// The masonry's course pitch, px: the first clear peak of the autocorrelation
// of the rows' level (the horizontal joints); 0 when the rows show none (a
// plain wall, a metal panel).
int CoursePitch(const cv::Mat& d, double px_m) {
  std::vector<double> profile;
  std::vector<float> values;
  for (int y = 0; y < d.rows; ++y) {
    values.clear();
    const float* row = d.ptr<float>(y);
    for (int x = 0; x < d.cols; ++x)
      if (std::isfinite(row[x])) values.push_back(row[x]);
    profile.push_back(4 * values.size() >= static_cast<std::size_t>(d.cols) ? Median(&values)
                                                                            : kNaN);
  }
  double mean = 0;
  int n = 0;
  for (double v : profile)
    if (std::isfinite(v)) {
      mean += v;
      ++n;
    }
  if (n < 10) return 0;
  mean /= n;
  for (double& v : profile) v = std::isfinite(v) ? v - mean : 0;
  const auto correlation = [&](int lag) {
    double sum = 0, a = 0, b = 0;
    for (std::size_t i = 0; i + static_cast<std::size_t>(lag) < profile.size(); ++i) {
      const double x = profile[i], y = profile[i + static_cast<std::size_t>(lag)];
      sum += x * y;
      a += x * x;
      b += y * y;
    }
    return a > 0 && b > 0 ? sum / std::sqrt(a * b) : 0;
  };
  const int lo = std::max(2, static_cast<int>(0.03 / px_m));
  const int hi = std::min(static_cast<int>(profile.size()) / 2, static_cast<int>(1.5 / px_m));
  std::vector<double> r(static_cast<std::size_t>(std::max(hi + 2, 0)), 0);
  for (int lag = lo - 1; lag <= hi + 1 && lag < static_cast<int>(r.size()); ++lag)
    r[static_cast<std::size_t>(lag)] = correlation(lag);
  for (int lag = lo; lag <= hi; ++lag) {
    const double v = r[static_cast<std::size_t>(lag)];
    if (v > 0.3 && v >= r[static_cast<std::size_t>(lag - 1)] &&
        v >= r[static_cast<std::size_t>(lag + 1)])
      return lag;
  }
  return 0;
}

// The median of `m` over the region less its median over a ring 1-3 cm
// outside (the ring's robust sigma in *sigma).
double AgainstRing(const cv::Mat& m, const Region& r, int ring_in, int ring_out, double* sigma) {
  const cv::Rect roi = cv::Rect(r.box.x - ring_out, r.box.y - ring_out, r.box.width + 2 * ring_out,
                                r.box.height + 2 * ring_out) &
                       cv::Rect(0, 0, m.cols, m.rows);
  std::vector<float> in, ring;
  for (const cv::Point& p : r.pixels) {
    const float v = m.at<float>(p);
    if (std::isfinite(v)) in.push_back(v);
  }
  // The ring as if the block went on (a region at its edge has half a ring).
  const cv::Rect unclipped(r.box.x - ring_out, r.box.y - ring_out, r.box.width + 2 * ring_out,
                           r.box.height + 2 * ring_out);
  cv::Mat whole(unclipped.size(), CV_8UC1, cv::Scalar(0));
  for (const cv::Point& p : r.pixels) whole.at<std::uint8_t>(p - unclipped.tl()) = 255;
  const cv::Mat near = Dilated(whole, ring_in), far = Dilated(whole, ring_out);
  std::size_t ring_area = 0;
  for (int y = 0; y < unclipped.height; ++y)
    for (int x = 0; x < unclipped.width; ++x) {
      if (!far.at<std::uint8_t>(y, x) || near.at<std::uint8_t>(y, x)) continue;
      ++ring_area;
      const cv::Point at(x + unclipped.x, y + unclipped.y);
      if (!roi.contains(at)) continue;
      const float v = m.at<float>(at);
      if (std::isfinite(v)) ring.push_back(v);
    }
  // Without most of its ring a region's depth is not measured (the wall's edge).
  if (in.empty() || ring.size() < 8 || 10 * ring.size() < 7 * ring_area) {
    *sigma = 0;
    return 0;
  }
  const double base = Median(&ring);
  for (float& v : ring) v = std::abs(v - static_cast<float>(base));
  *sigma = 1.4826 * Median(&ring);
  return Median(&in) - base;
}

// Step 3 on the coarse residual `m` (cell `f` px).
void Regions(const cv::Mat& m, int f, double sigma_mm, const DefectSuggestOptions& o,
             std::vector<DefectCandidate>* out) {
  const double cell_m = f * o.mm_per_px / 1000;
  const double threshold = std::max(o.min_depth_mm, o.min_sigmas * sigma_mm);
  const int min_cells = static_cast<int>(std::ceil(o.min_area_m2 / (cell_m * cell_m)));
  const int ring_in = std::max(1, static_cast<int>(std::lround(0.01 / cell_m)));
  const int ring_out = std::max(ring_in + 2, static_cast<int>(std::lround(0.04 / cell_m)));
  for (int sign : {+1, -1}) {
    cv::Mat signed_m = sign * m;
    for (const Region& r : Components(signed_m > threshold, min_cells)) {
      if (static_cast<double>(r.pixels.size()) * cell_m * cell_m > o.max_area_m2) continue;
      double ring_sigma = 0;
      const double depth = AgainstRing(m, r, ring_in, ring_out, &ring_sigma);
      if (sign * depth < threshold) continue;
      DefectCandidate c;
      c.depth_mm = depth;
      c.sigmas = std::abs(depth) / std::max({ring_sigma, sigma_mm, 0.1});
      if (c.sigmas < o.min_sigmas) continue;
      c.area_m2 = static_cast<double>(r.pixels.size()) * cell_m * cell_m;
      c.category = sign < 0                      ? "displaced"
                   : depth >= o.missing_brick_mm ? "missing_brick"
                                                 : "spalling";
      c.score = Score(c.sigmas, std::sqrt(c.area_m2));
      cv::Mat mask(r.box.size() + cv::Size(2, 2), CV_8UC1, cv::Scalar(0));
      for (const cv::Point& p : r.pixels)
        mask.at<std::uint8_t>(p - r.box.tl() + cv::Point(1, 1)) = 255;
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      const auto largest =
          std::max_element(contours.begin(), contours.end(),
                           [](const auto& a, const auto& b) { return a.size() < b.size(); });
      if (largest != contours.end()) {
        std::vector<cv::Point> simple;
        cv::approxPolyDP(*largest, simple, 1.0, true);
        for (const cv::Point& p : simple) {
          const cv::Point q = p + r.box.tl() - cv::Point(1, 1);
          c.shape.emplace_back((q.x + 0.5) * f, (q.y + 0.5) * f);
        }
      }
      c.box = cv::Rect(r.box.x * f, r.box.y * f, r.box.width * f, r.box.height * f);
      out->push_back(std::move(c));
    }
  }
}

}  // namespace

std::string DefectSuggestOptions::Check() const {
  if (!(mm_per_px > 0)) return "the wall's scale (mm per px) must be positive";
  if (!(row_window_m > 0.1)) return "the row window must be longer than 0.1 m";
  if (!(coarse_m > 0)) return "the coarse cell must be positive";
  if (!(min_area_m2 > 0) || !(max_area_m2 > min_area_m2))
    return "the area range must be positive and increasing";
  if (!(min_depth_mm > 0) || !(min_sigmas > 0) || !(max_protrusion_mm > min_depth_mm))
    return "the depth thresholds must be positive, the protrusion limit above the depth";
  if (!(crack_min_length_m > 0) || !(crack_link_m >= 0) || !(joint_straight_m > 0))
    return "the crack lengths must be positive";
  return {};
}

std::vector<DefectCandidate> SuggestDefectsInBlock(const cv::Mat& deviation_mm,
                                                   const DefectSuggestOptions& o,
                                                   DefectBlockSummary* summary) {
  if (deviation_mm.empty()) return {};
  if (deviation_mm.type() != CV_32FC1)
    throw InputError("defect suggestions: the deviation layer must be float32 millimetres");
  if (const std::string e = o.Check(); !e.empty()) throw InputError("defect suggestions: " + e);
  DefectBlockSummary local;
  DefectBlockSummary& s = summary ? *summary : local;
  std::vector<DefectCandidate> out;
  if (deviation_mm.empty()) return out;
  const double px_m = o.mm_per_px / 1000;
  const int f = std::max(1, static_cast<int>(std::lround(o.coarse_m / px_m)));
  const double cell_m = f * px_m;

  // Step 1: installations and openings on the coarse grid, after the columns'
  // level over the whole block (at least the wall's height that an opening spans).
  const cv::Mat levelled = WithoutColumnLevel(deviation_mm, 2 * deviation_mm.rows + 2, 0.3);
  const cv::Mat coarse = CoarseMean(levelled, f);
  const cv::Mat coarse_median = NanMedian5(coarse);
  // Installations from the layer itself: the columns' level would take a
  // ladder's rails, which stand out the whole way up.
  cv::Mat installation = CoarseMean(deviation_mm, f) < -o.max_protrusion_mm;
  cv::Mat opening(coarse.size(), CV_8UC1, cv::Scalar(0));
  const int large = static_cast<int>(std::ceil(o.max_area_m2 / (cell_m * cell_m)));
  for (const Region& r : Components(coarse_median > o.opening_depth_mm, large))
    for (const cv::Point& p : r.pixels) opening.at<std::uint8_t>(p) = 255;
  const int gap = static_cast<int>(std::lround(o.installation_gap_m / cell_m));
  if (gap > 1)
    cv::morphologyEx(installation, installation, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(1, gap)));
  const int margin = std::max(1, static_cast<int>(std::lround(0.05 / cell_m)));
  const int installation_margin =
      std::max(1, static_cast<int>(std::lround(o.installation_margin_m / cell_m)));
  cv::Mat masked = Dilated(installation, installation_margin) | Dilated(opening, margin),
          full_masked;
  cv::resize(masked, full_masked, cv::Size(masked.cols * f, masked.rows * f), 0, 0,
             cv::INTER_NEAREST);
  full_masked = full_masked(cv::Rect(0, 0, deviation_mm.cols, deviation_mm.rows));
  s.masked_installation_px += static_cast<std::size_t>(cv::countNonZero(installation)) * f * f;
  s.masked_opening_px += static_cast<std::size_t>(cv::countNonZero(opening)) * f * f;
  cv::Mat d = levelled.clone();
  d.setTo(kNaN, full_masked);
  // The edge of the data: the surface behind the deviation is fitted to
  // points on one side only there (the coverage's top and bottom, the
  // spiral's ends), so the wall within `edge_margin_m` of no data is left out.
  // The block's own border counts as an edge: at the layer's border it is
  // one, inside the wall it lies in the margin a block is read with (wider).
  if (o.edge_margin_m > 0) {
    cv::Mat no_data = deviation_mm != deviation_mm;  // NaN
    cv::rectangle(no_data, cv::Rect(0, 0, no_data.cols, no_data.rows), cv::Scalar(255), 1);
    {
      cv::Mat coarse_no_data;
      cv::resize(no_data, coarse_no_data, coarse.size(), 0, 0, cv::INTER_AREA);
      const int edge = std::max(1, static_cast<int>(std::lround(o.edge_margin_m / cell_m)));
      cv::Mat near_edge = Dilated(coarse_no_data > 0, edge), full_near_edge;
      cv::resize(near_edge, full_near_edge, cv::Size(near_edge.cols * f, near_edge.rows * f), 0, 0,
                 cv::INTER_NEAREST);
      full_near_edge = full_near_edge(cv::Rect(0, 0, d.cols, d.rows));
      s.edge_px += static_cast<std::size_t>(cv::countNonZero(full_near_edge & ~no_data));
      d.setTo(kNaN, full_near_edge);
    }
  }

  // Step 2: the columns' level within `row_window_m` up the wall, then the rows'
  // (the horizontal joints); a low quantile, the face level, for both.
  const int window = static_cast<int>(std::lround(o.row_window_m / px_m));
  const cv::Mat columns_levelled = WithoutColumnLevel(d, window, 0.3);
  const cv::Mat residual = WithoutRowLevel(columns_levelled, window, 0.3);
  const cv::Mat valid = residual == residual;  // not NaN
  s.residual_sigma_mm = RobustSigma(residual);

  // Step 3: recesses and protrusions, coarse.
  const cv::Mat residual_coarse = NanMedian5(CoarseMean(residual, f));
  Regions(residual_coarse, f, RobustSigma(residual_coarse, 1), o, &out);

  // Step 4: cracks, full resolution.
  s.course_pitch_px = CoursePitch(columns_levelled, px_m);
  Cracks(residual, valid, s.course_pitch_px, o, &out, &s);
  return out;
}

}  // namespace flue::recon
