#include "reconstruction/stereo_features.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"

namespace flue::recon {
namespace {

cv::Mat Grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

// The rectified image seen with the baseline along x (transposed for a rig
// rectified to columns), so the search below always runs along a row.
cv::Mat RectifiedAlongX(const cv::Mat& grey, const io::RemapTables& maps, bool transpose) {
  cv::Mat out;
  cv::remap(grey, out, maps.map_x, maps.map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  if (transpose) out = out.t();
  return out;
}

// The pair rectified and seen with the baseline along x, cam1 on the right.
struct AlongX {
  bool columns = false;  // the rig is rectified to columns: images transposed
  int sign = 1;          // -1: cam1 was on the left, both images mirrored
  cv::Mat left, right;   // grey
  cv::Mat colour;        // rectified cam0 in colour, along x but not mirrored; empty for grey input
  double f = 0, baseline = 0;
  cv::Rect core;  // the rectification's core, along x (and mirrored with the images)
  cv::Mat shows0;  // which pixels of `left` show cam0 (not a grown rectification's fill)
};

AlongX PrepareAlongX(const cv::Mat& image0, const cv::Mat& image1, const io::StereoRig& rig,
                     const io::StereoRectification& rect, const StereoFeatureOptions& o,
                     bool along_x_colour) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (image0.cols != rig.cam0.width() || image0.rows != rig.cam0.height() ||
      image1.cols != rig.cam1.width() || image1.rows != rig.cam1.height())
    throw InputError("stereo images do not have the calibrated size");
  if (rect.maps0.map_x.empty() || rect.maps1.map_x.empty())
    throw InputError("stereo matching needs a rectification with remap tables");
  AlongX in;
  in.columns = rect.axis == io::DisparityAxis::kColumns;
  const int along = in.columns ? 1 : 0;
  in.left = RectifiedAlongX(Grey(image0), rect.maps0, in.columns);
  in.right = RectifiedAlongX(Grey(image1), rect.maps1, in.columns);
  if (image0.channels() == 3) {
    cv::remap(image0, in.colour, rect.maps0.map_x, rect.maps0.map_y, cv::INTER_LINEAR);
    if (in.columns && along_x_colour) in.colour = in.colour.t();
  }
  in.f = in.columns ? rect.rectified.intrinsics().fy : rect.rectified.intrinsics().fx;
  in.baseline = std::abs(rect.cam1_in_rect0[along]);
  in.sign = rect.cam1_in_rect0[along] > 0 ? 1 : -1;
  in.core = rect.core.empty() ? cv::Rect(0, 0, rect.rectified.width(), rect.rectified.height())
                              : rect.core;
  if (in.columns) in.core = cv::Rect(in.core.y, in.core.x, in.core.height, in.core.width);
  in.shows0 = in.columns ? cv::Mat(rect.maps0.shows.t()) : rect.maps0.shows;
  // SGBM wants cam1 on the right (x1 = x0 - d): mirror both when it is left.
  if (in.sign < 0) {
    cv::flip(in.left, in.left, 1);
    cv::flip(in.right, in.right, 1);
    cv::Mat mirrored;  // never in place: the rectification is shared by threads
    cv::flip(in.shows0, mirrored, 1);
    in.shows0 = mirrored;
    in.core.x = in.left.cols - in.core.x - in.core.width;
  }
  return in;
}

struct Match {
  double disparity = 0;  // x0 - x1 in the along-x images, sub-pixel
  bool ok = false;
};

// Refines disparity `guess` of (x, y) in `left` against row y of `right` by
// normalised cross-correlation within +-refine_px, sub-pixel by a parabola.
Match Refine(const cv::Mat& left, const cv::Mat& right, int x, int y, double guess,
             const StereoFeatureOptions& o) {
  const int h = o.patch_px / 2;
  Match m;
  const int d0 = static_cast<int>(std::lround(guess));
  const int x_lo = x - d0 - o.refine_px - 1, x_hi = x - d0 + o.refine_px + 1;
  if (x - h < 0 || y - h < 0 || x + h >= left.cols || y + h >= left.rows) return m;
  if (x_lo - h < 0 || x_hi + h >= right.cols) return m;
  const cv::Mat templ = left(cv::Rect(x - h, y - h, o.patch_px, o.patch_px));
  const cv::Mat strip = right(cv::Rect(x_lo - h, y - h, x_hi - x_lo + o.patch_px, o.patch_px));
  cv::Mat score;
  cv::matchTemplate(strip, templ, score, cv::TM_CCOEFF_NORMED);
  const float* s = score.ptr<float>(0);
  const int n = score.cols;
  int best = 0;
  for (int i = 1; i < n; ++i)
    if (s[i] > s[best]) best = i;
  if (s[best] < o.min_correlation || best == 0 || best == n - 1) return m;
  const double l = s[best - 1], c = s[best], r = s[best + 1];
  const double denominator = l - 2 * c + r;
  const double offset = denominator < 0 ? 0.5 * (l - r) / denominator : 0;
  m.disparity = x - (x_lo + best + offset);
  m.ok = m.disparity > 0;
  return m;
}

// SGBM disparities (16 x px) of `left` for d in [d_min, d_max]. SGBM leaves
// the first min + num disparities columns empty (their search would leave the
// image): both images are padded by that much, so that every pixel whose match
// lies inside the right image gets a disparity. Unpadded, the band was a third
// of the image at a 0.3 m minimum depth, and no map point, mesh or vignetting
// observation came from it. P1, P2 as OpenCV's documentation suggests for a
// one-channel image.
cv::Mat PaddedSgbm(const cv::Mat& left, const cv::Mat& right, int d_min, int d_max, int block,
                   const StereoFeatureOptions& o, int uniqueness) {
  const int disparities = ((d_max - d_min) / 16 + 1) * 16;
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(
      d_min, disparities, block, 8 * block * block, 32 * block * block, o.sgbm_left_right_px,
      o.sgbm_prefilter_cap, uniqueness, o.sgbm_speckle_px, 2, cv::StereoSGBM::MODE_SGBM);
  const int pad = d_min + disparities;
  cv::Mat left_padded, right_padded, disparity_padded;
  cv::copyMakeBorder(left, left_padded, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::copyMakeBorder(right, right_padded, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar(0));
  sgbm->compute(left_padded, right_padded, disparity_padded);
  return disparity_padded(cv::Rect(pad, 0, left.cols, left.rows)).clone();
}

// SGBM's penalties and derivative prefilter are fixed, while the LED's
// fall-off and the vignetting leave the image corners with a fraction of the
// centre's contrast: SGBM sees them as featureless. It matches images divided
// by their local mean (flat-fielded) instead, and so does the NCC refinement.
// The mean's sigma is relative to `width`: the core's, so a grown
// rectification flattens as the plain one does.
// The mean is blurred at a quarter of the size when its sigma allows (it is
// smooth at that scale): a 117-tap kernel at 960 px took ~28 ms a keyframe.
void FlattenInPlace(cv::Mat& image, int width, const StereoFeatureOptions& o) {
  if (o.sgbm_flatten <= 0) return;
  const double sigma = o.sgbm_flatten * width;
  cv::Mat level, low;
  image.convertTo(level, CV_32F);
  if (sigma >= 8 && image.cols >= 64 && image.rows >= 64) {
    cv::Mat small;
    cv::resize(level, small, cv::Size(), 0.25, 0.25, cv::INTER_AREA);
    cv::GaussianBlur(small, small, cv::Size(), sigma / 4);
    cv::resize(small, low, level.size(), 0, 0, cv::INTER_LINEAR);
  } else {
    cv::GaussianBlur(level, low, cv::Size(), sigma);
  }
  cv::Mat flat = level / (low + 1.0f) * 128.0f;
  flat.convertTo(image, CV_8U);
}

// SGBM disparities (16 x px) of the along-x images, cam1 on the right, within
// the depth limits; *d_min_out is the smallest disparity searched (values at
// or below (d_min - 1) * 16 mean "none").
cv::Mat SgbmDisparity(const cv::Mat& left, const cv::Mat& right, const cv::Mat& shows0, double f,
                      double baseline, const StereoFeatureOptions& o, int* d_min_out) {
  int d_min = std::max(1, static_cast<int>(std::floor(f * baseline / o.max_depth_m)));
  int d_max = static_cast<int>(std::ceil(f * baseline / o.min_depth_m));
  // SGBM's cost grows with the disparity range, and the depth limits allow a
  // wide one (0.3-8 m: 1-390 px at 960 px) where the wall spans a narrow one.
  // A pass at a quarter of the size finds that span; the full pass searches it
  // with a margin. Not from the pixels at the bottom of the coarse range:
  // surfaces beyond the depth limit pile up there, and so do the pixels whose
  // match lies beyond cam1's border (a band as wide as the disparity, 7-11 % of
  // the image), which held the range's low end at the depth limit. Nor from
  // the fill of a grown rectification (black matched to black, at any
  // disparity; on the demo sample its pixels moved the span's ends little: what
  // widened it is the aliasing below).
  bool narrowed = false;  // to the coarse pass's cluster
  if (o.coarse_range) {
    cv::Mat left4, right4, shows4;
    cv::pyrDown(left, left4);
    cv::pyrDown(left4, left4);
    cv::pyrDown(right, right4);
    cv::pyrDown(right4, right4);
    // A coarse pixel shows cam0 where all of its 4 x 4 pixels do.
    cv::erode(shows0, shows4, cv::Mat::ones(4, 4, CV_8U), cv::Point(0, 0));
    cv::resize(shows4, shows4, left4.size(), 0, 0, cv::INTER_NEAREST);
    const int c_min = std::max(1, d_min / 4), c_max = d_max / 4 + 1;
    const cv::Mat coarse = PaddedSgbm(left4, right4, c_min, c_max, 5, o, o.sgbm_uniqueness);
    std::vector<short> found;
    for (int y = 0; y < coarse.rows; ++y)
      for (int x = 0; x < coarse.cols; ++x)
        if (const short d = coarse.at<short>(y, x);
            d > (c_min + 1) * 16 && shows4.at<std::uint8_t>(y, x))
          found.push_back(d);
    if (found.size() >= 100) {
      const auto at = [&](double q) {
        auto it =
            found.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(found.size() - 1));
        std::nth_element(found.begin(), it, found.end());
        return 4.0 * *it / 16.0;
      };
      double lo = at(0.01), hi = at(0.99);
      // The coarse pass aliases on repetitive masonry (a brick's length off,
      // in patches of 5-10 % of the image) and piles up at its lowest
      // disparities along the border: the 1-99 % span was 3-9x the wall's on
      // the demo sample. The wall is the histogram's peak with the bins that
      // join it (a gap: two bins under 0.1 % of the pixels each); when that
      // cluster holds at least half of the pixels (66-90 % there), it is the
      // range.
      if (o.coarse_cluster) {
        std::vector<std::size_t> bins(static_cast<std::size_t>(c_max - c_min + 3), 0);
        for (const short d : found)
          ++bins[std::min(bins.size() - 1, static_cast<std::size_t>(d / 16 - c_min))];
        const std::size_t peak = static_cast<std::size_t>(
            std::max_element(bins.begin(), bins.end()) - bins.begin());
        const std::size_t empty = found.size() / 1000;
        const auto filled = [&](std::ptrdiff_t b) {
          return b >= 0 && b < static_cast<std::ptrdiff_t>(bins.size()) &&
                 bins[static_cast<std::size_t>(b)] > empty;
        };
        auto first = static_cast<std::ptrdiff_t>(peak), last = first;
        while (filled(first - 1) || filled(first - 2)) --first;
        while (filled(last + 1) || filled(last + 2)) ++last;
        std::size_t held = 0;
        for (std::ptrdiff_t b = first; b <= last; ++b) held += bins[static_cast<std::size_t>(b)];
        if (held * 2 >= found.size()) {
          narrowed = true;
          lo = 4.0 * static_cast<double>(first + c_min);
          hi = 4.0 * static_cast<double>(last + c_min + 1);
        }
      }
      // 8 px was enough for the 1-99 % span; the cluster's tighter ends take
      // 16 (docs/tuning.md).
      const double margin = 16 + 0.1 * (hi - lo);
      d_min = std::max(d_min, static_cast<int>(std::floor(lo - margin)));
      d_max = std::min(d_max, static_cast<int>(std::ceil(hi + margin)));
    }
  }
  // A range narrowed to the wall offers an aliased match fewer rivals, so the
  // uniqueness test keeps more of them: it asks a larger margin there.
  const int uniqueness = narrowed ? o.sgbm_uniqueness_narrow : o.sgbm_uniqueness;

  if (o.sgbm_level == 0) {
    *d_min_out = d_min;
    return PaddedSgbm(left, right, d_min, d_max, o.sgbm_block_px, o, uniqueness);
  }
  // At pyramid level L (1/2^L of the size): SGBM's cost falls with the pixels
  // and the disparity range, 2^(3L) times. Its disparities are brought back to
  // the full image, each covering the 2^L x 2^L pixels it was decimated from;
  // the features refine theirs at full size (Refine), the mesh's block medians
  // take them as they are.
  const int scale = 1 << o.sgbm_level;
  cv::Mat small_left = left, small_right = right;
  for (int l = 0; l < o.sgbm_level; ++l) {
    cv::pyrDown(small_left, small_left);
    cv::pyrDown(small_right, small_right);
  }
  const int s_min = std::max(1, d_min / scale), s_max = (d_max + scale - 1) / scale;
  const cv::Mat small =
      PaddedSgbm(small_left, small_right, s_min, s_max, o.sgbm_block_px, o, uniqueness);
  // Nothing found stays below (s_min - 1) * 16 * scale <= (d_min_out - 1) * 16.
  *d_min_out = s_min * scale;
  cv::Mat full(left.size(), CV_16S);
  for (int y = 0; y < full.rows; ++y) {
    const short* from = small.ptr<short>(std::min(y / scale, small.rows - 1));
    short* to = full.ptr<short>(y);
    for (int x = 0; x < full.cols; ++x)
      to[x] = static_cast<short>(from[std::min(x / scale, small.cols - 1)] * scale);
  }
  return full;
}

}  // namespace

std::string StereoFeatureOptions::Check() const {
  if (max_features < 10) return "at least 10 features per image";
  if (!(min_distance >= 0 && min_distance < 0.5)) return "corner distance must be in [0, 0.5)";
  if (!(corner_quality > 0 && corner_quality < 1)) return "corner quality must be in (0, 1)";
  if (!(smoothing_px >= 0)) return "smoothing must not be negative";
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m)) return "depth range must be 0 < min < max";
  if (patch_px < 3 || patch_px % 2 == 0) return "correlation patch must be odd, at least 3 px";
  if (!(min_correlation > 0 && min_correlation < 1)) return "minimum correlation must be in (0, 1)";
  if (refine_px < 1) return "refinement window must be at least 1 px";
  if (dense_stride_px < 0) return "dense stride must not be negative";
  if (!(dense_min_valid > 0 && dense_min_valid <= 1))
    return "dense points' valid fraction must be in (0, 1]";
  if (sgbm_block_px < 3 || sgbm_block_px % 2 == 0) return "SGBM block must be odd, at least 3 px";
  if (sgbm_level < 0 || sgbm_level > 2) return "SGBM pyramid level must be 0, 1 or 2";
  if (sgbm_prefilter_cap < 1 || sgbm_prefilter_cap > 63) return "SGBM prefilter cap must be 1-63";
  if (sgbm_uniqueness < 0 || sgbm_uniqueness > 100 || sgbm_uniqueness_narrow < 0 ||
      sgbm_uniqueness_narrow > 100)
    return "SGBM uniqueness must be 0-100 %";
  if (sgbm_speckle_px < 0) return "SGBM speckle window must not be negative";
  if (sgbm_left_right_px < -1) return "SGBM left-right check: -1 (off) or a tolerance in px";
  if (!(sgbm_flatten >= 0 && sgbm_flatten < 0.5))
    return "SGBM flat-field sigma must be in [0, 0.5)";
  return {};
}

StereoFeatures ExtractStereoFeatures(const cv::Mat& image0, const cv::Mat& image1,
                                     const io::StereoRig& rig, const io::StereoRectification& rect,
                                     const StereoFeatureOptions& o) {
  AlongX in = PrepareAlongX(image0, image1, rig, rect, o, true);
  const bool columns = in.columns;
  const int along = columns ? 1 : 0;
  const cv::Mat& left = in.left;
  const cv::Mat& right = in.right;
  const cv::Mat& colour = in.colour;
  const double f = in.f, baseline = in.baseline;
  const int sign = in.sign;
  // Detection on a lightly smoothed image: corners of the wall's grain, not of
  // the sensor noise (before flat-fielding, which lifts the noise of the dark
  // corners with their contrast).
  cv::Mat smooth;
  cv::GaussianBlur(left, smooth, cv::Size(), o.smoothing_px);
  FlattenInPlace(in.left, in.core.width, o);
  FlattenInPlace(in.right, in.core.width, o);
  int d_min = 0;
  const cv::Mat disparity16 = SgbmDisparity(left, right, in.shows0, f, baseline, o, &d_min);
  // Corners only in the core: a rectification grown to cover the input adds
  // the lens's distorted border, whose corners hurt the bundle adjustment
  // (mock-up ATE 2.8 -> 4.8 mm with them). Its SGBM points still reach the mesh.
  // (Detected in the core's view of the image, whose derivatives still see the
  // pixels around it.)
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(smooth(in.core), corners, o.max_features, o.corner_quality,
                          std::max(1.0, o.min_distance * in.core.width), cv::noArray(), 5);
  for (cv::Point2f& c : corners) c += cv::Point2f(in.core.tl());
  StereoFeatures out;
  out.corners = corners.size();
  const Eigen::Matrix3d cam0_from_rect0 = rect.rect0_from_cam0.transpose();
  const Eigen::Matrix3d cam1_from_rect1 = rect.rect1_from_cam1.transpose();
  for (const cv::Point2f& corner : corners) {
    const int x = static_cast<int>(std::lround(corner.x));
    const int y = static_cast<int>(std::lround(corner.y));
    const short coarse = disparity16.at<short>(y, x);
    if (coarse <= (d_min - 1) * 16) continue;  // SGBM found nothing it trusts
    const Match m = Refine(left, right, x, y, coarse / 16.0, o);
    if (!m.ok) continue;
    // Back from the mirrored images to the rectified image's own coordinates.
    const int xr = sign < 0 ? left.cols - 1 - x : x;
    // Back to the rectified image's own axes, then to the raw cameras.
    const Eigen::Vector2d p0 = columns ? Eigen::Vector2d(y, xr) : Eigen::Vector2d(xr, y);
    Eigen::Vector2d p1 = p0;
    p1[along] -= sign * m.disparity;
    const double z = f * baseline / m.disparity;
    const Eigen::Vector3d in_rect0 = rect.rectified.Unproject(p0) * z;
    const auto raw0 = rig.cam0.Project(cam0_from_rect0 * in_rect0);
    const auto raw1 = rig.cam1.Project(cam1_from_rect1 * rect.rectified.Unproject(p1));
    if (!raw0 || !raw1 || !rig.cam0.Contains(*raw0) || !rig.cam1.Contains(*raw1)) continue;
    out.pixel0.push_back(*raw0);
    out.pixel1.push_back(*raw1);
    out.point_cam0.push_back(cam0_from_rect0 * in_rect0);
    out.disparity_px.push_back(m.disparity);
    Eigen::Matrix<std::uint8_t, 3, 1> rgb;
    if (!colour.empty()) {
      const cv::Vec3b c = colour.at<cv::Vec3b>(y, xr);
      rgb = {c[2], c[1], c[0]};
    } else {
      const std::uint8_t g = left.at<std::uint8_t>(y, x);  // mirrored with x
      rgb = {g, g, g};
    }
    out.rgb.push_back(rgb);
  }
  if (o.dense_stride_px > 0) {
    // One point per block of the grid: the median of the block's valid
    // disparities, at the mean of their pixels. SGBM's filters leave holes
    // all over a noisy image; a point per block where a quarter of it matched
    // reaches the edges of the coverage, which only one keyframe sees.
    const int block = o.dense_stride_px;
    const auto need = static_cast<std::size_t>(std::ceil(o.dense_min_valid * block * block));
    // Which rectified pixels show each camera (not a grown rectification's
    // fill), along x as the disparities are.
    const auto along_x = [&](const cv::Mat& shows) {
      const cv::Mat out = columns ? cv::Mat(shows.t()) : shows;  // may share the rectification's
      if (sign > 0) return out;
      cv::Mat mirrored;  // never in place: the rectification is shared by threads
      cv::flip(out, mirrored, 1);
      return mirrored;
    };
    const cv::Mat shows0 = along_x(rect.maps0.shows), shows1 = along_x(rect.maps1.shows);
    std::vector<short> found;
    for (int by = 0; by < left.rows; by += block)
      for (int bx = 0; bx < left.cols; bx += block) {
        found.clear();
        double sum_x = 0, sum_y = 0;
        for (int y = by; y < std::min(by + block, left.rows); ++y)
          for (int x = bx; x < std::min(bx + block, left.cols); ++x) {
            // Surfaces beyond the depth limit, and pixels whose match lies
            // beyond cam1's border, pile up at the smallest disparity searched.
            const short d16 = disparity16.at<short>(y, x);
            if (d16 <= (d_min + 1) * 16) continue;
            // Both pixels must show their camera, not a grown rectification's fill.
            const int x1 = x - static_cast<int>(std::lround(d16 / 16.0));
            if (!shows0.at<std::uint8_t>(y, x) || x1 < 0 || !shows1.at<std::uint8_t>(y, x1))
              continue;
            found.push_back(d16);
            sum_x += x;
            sum_y += y;
          }
        if (found.empty() || found.size() < need) continue;
        const auto middle = found.begin() + static_cast<std::ptrdiff_t>(found.size() / 2);
        std::nth_element(found.begin(), middle, found.end());
        const double x = sum_x / static_cast<double>(found.size());
        const double y = sum_y / static_cast<double>(found.size());
        const double xr = sign < 0 ? left.cols - 1 - x : x;
        const Eigen::Vector2d p0 = columns ? Eigen::Vector2d(y, xr) : Eigen::Vector2d(xr, y);
        const double z = f * baseline / (*middle / 16.0);
        out.dense_cam0.push_back(cam0_from_rect0 * (rect.rectified.Unproject(p0) * z));
        const int xi = static_cast<int>(std::lround(x)), yi = static_cast<int>(std::lround(y));
        const int xri = sign < 0 ? left.cols - 1 - xi : xi;
        Eigen::Matrix<std::uint8_t, 3, 1> rgb;
        if (!colour.empty()) {
          const cv::Vec3b c = colour.at<cv::Vec3b>(yi, xri);
          rgb = {c[2], c[1], c[0]};
        } else {
          const std::uint8_t g = left.at<std::uint8_t>(yi, xi);
          rgb = {g, g, g};
        }
        out.dense_rgb.push_back(rgb);
      }
  }
  return out;
}

RectifiedDepth ComputeRectifiedDepth(const cv::Mat& image0, const cv::Mat& image1,
                                     const io::StereoRig& rig,
                                     const io::StereoRectification& rectification,
                                     const StereoFeatureOptions& options) {
  AlongX in = PrepareAlongX(image0, image1, rig, rectification, options, false);
  FlattenInPlace(in.left, in.core.width, options);
  FlattenInPlace(in.right, in.core.width, options);
  int d_min = 0;
  const cv::Mat disparity16 =
      SgbmDisparity(in.left, in.right, in.shows0, in.f, in.baseline, options, &d_min);
  cv::Mat disparity;
  disparity16.convertTo(disparity, CV_32F, 1.0 / 16);
  // Surfaces beyond the depth limit pile up at the smallest disparity
  // searched; the first pixel above it is not trusted either.
  disparity.setTo(std::numeric_limits<float>::quiet_NaN(), disparity16 <= (d_min + 1) * 16);
  cv::Mat depth(disparity.size(), CV_32F);
  const float fb = static_cast<float>(in.f * in.baseline);
  for (int y = 0; y < depth.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    float* z = depth.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x)
      z[x] = d[x] > 0 ? fb / d[x] : std::numeric_limits<float>::quiet_NaN();  // NaN stays NaN
  }
  if (in.sign < 0) cv::flip(depth, depth, 1);
  if (in.columns) depth = depth.t();
  // Rectified pixels that cam0 never saw (cover_input grows the rectified
  // image past a distorted border) matched the remap's black fill.
  // (PrepareAlongX made sure the remap tables exist; they have depth's size.)
  depth.setTo(std::numeric_limits<float>::quiet_NaN(), rectification.maps0.shows == 0);
  RectifiedDepth out;
  out.depth_m = depth;
  out.colour = in.colour;
  if (out.colour.empty())
    cv::remap(Grey(image0), out.colour, rectification.maps0.map_x, rectification.maps0.map_y,
              cv::INTER_LINEAR);
  return out;
}

}  // namespace flue::recon
