#include "reconstruction/stereo_features.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/features2d.hpp>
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

struct Match {
  double disparity = 0;  // x0 - x1 in the along-x images, sub-pixel
  bool ok = false;
};

// Finds the patch of `left` at (x, y) on row y of `right`, disparities
// [d_min, d_max] (x1 = x0 - sign * d).
Match Correlate(const cv::Mat& left, const cv::Mat& right, int x, int y, int d_min, int d_max,
                int sign, const StereoFeatureOptions& o) {
  const int h = o.patch_px / 2;
  Match m;
  if (x - h < 0 || y - h < 0 || x + h >= left.cols || y + h >= left.rows) return m;
  // The search strip in `right`, clipped to the image.
  const int x_lo = sign > 0 ? x - d_max : x + d_min, x_hi = sign > 0 ? x - d_min : x + d_max;
  const int a = std::max(h, x_lo), b = std::min(right.cols - 1 - h, x_hi);
  if (b - a < 2) return m;
  const cv::Mat templ = left(cv::Rect(x - h, y - h, o.patch_px, o.patch_px));
  const cv::Mat strip = right(cv::Rect(a - h, y - h, b - a + o.patch_px, o.patch_px));
  cv::Mat score;
  cv::matchTemplate(strip, templ, score, cv::TM_CCOEFF_NORMED);
  const float* s = score.ptr<float>(0);
  const int n = score.cols;
  int best = 0;
  for (int i = 1; i < n; ++i)
    if (s[i] > s[best]) best = i;
  if (s[best] < o.min_correlation || best == 0 || best == n - 1) return m;
  for (int i = 0; i < n; ++i)
    if (std::abs(i - best) > 2 && s[i] > s[best] - o.uniqueness) return m;
  // Parabola through the peak and its neighbours.
  const double l = s[best - 1], c = s[best], r = s[best + 1];
  const double denominator = l - 2 * c + r;
  const double offset = denominator < 0 ? 0.5 * (l - r) / denominator : 0;
  const double x1 = a + best + offset;
  m.disparity = sign * (x - x1);
  m.ok = m.disparity > 0;
  return m;
}

}  // namespace

std::string StereoFeatureOptions::Check() const {
  if (max_features < 10) return "at least 10 features per image";
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m)) return "depth range must be 0 < min < max";
  if (patch_px < 3 || patch_px % 2 == 0) return "correlation patch must be odd, at least 3 px";
  if (!(min_correlation > 0 && min_correlation < 1)) return "minimum correlation must be in (0, 1)";
  if (!(uniqueness >= 0)) return "uniqueness margin must not be negative";
  return {};
}

StereoFeatures ExtractStereoFeatures(const cv::Mat& image0, const cv::Mat& image1,
                                     const io::StereoRig& rig,
                                     const io::StereoRectification& rect,
                                     const StereoFeatureOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (image0.cols != rig.cam0.width() || image0.rows != rig.cam0.height() ||
      image1.cols != rig.cam1.width() || image1.rows != rig.cam1.height())
    throw InputError("stereo images do not have the calibrated size");
  if (rect.maps0.map_x.empty() || rect.maps1.map_x.empty())
    throw InputError("stereo features need a rectification with remap tables");
  const bool columns = rect.axis == io::DisparityAxis::kColumns;
  const int along = columns ? 1 : 0;
  const cv::Mat left = RectifiedAlongX(Grey(image0), rect.maps0, columns);
  const cv::Mat right = RectifiedAlongX(Grey(image1), rect.maps1, columns);
  cv::Mat colour;
  if (image0.channels() == 3) {
    cv::remap(image0, colour, rect.maps0.map_x, rect.maps0.map_y, cv::INTER_LINEAR);
    if (columns) colour = colour.t();
  }
  const double f = columns ? rect.rectified.intrinsics().fy : rect.rectified.intrinsics().fx;
  const double baseline = std::abs(rect.cam1_in_rect0[along]);
  const int sign = rect.cam1_in_rect0[along] > 0 ? 1 : -1;
  const int d_min = std::max(1, static_cast<int>(std::floor(f * baseline / o.max_depth_m)));
  const int d_max = static_cast<int>(std::ceil(f * baseline / o.min_depth_m));

  cv::Ptr<cv::ORB> orb = cv::ORB::create(o.max_features, 1.2f, 8, 19, 0, 2, cv::ORB::HARRIS_SCORE,
                                         31, static_cast<int>(o.fast_threshold));
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  orb->detectAndCompute(left, cv::noArray(), keypoints, descriptors);
  StereoFeatures out;
  out.keypoints = keypoints.size();
  const Eigen::Matrix3d cam0_from_rect0 = rect.rect0_from_cam0.transpose();
  const Eigen::Matrix3d cam1_from_rect1 = rect.rect1_from_cam1.transpose();
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    const int x = static_cast<int>(std::lround(keypoints[i].pt.x));
    const int y = static_cast<int>(std::lround(keypoints[i].pt.y));
    const Match m = Correlate(left, right, x, y, d_min, d_max, sign, o);
    if (!m.ok) continue;
    // Back to the rectified image's own axes, then to the raw cameras.
    const Eigen::Vector2d p0 = columns ? Eigen::Vector2d(y, x) : Eigen::Vector2d(x, y);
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
      const cv::Vec3b c = colour.at<cv::Vec3b>(y, x);
      rgb = {c[2], c[1], c[0]};
    } else {
      const std::uint8_t g = left.at<std::uint8_t>(y, x);
      rgb = {g, g, g};
    }
    out.rgb.push_back(rgb);
    out.descriptors.push_back(descriptors.row(static_cast<int>(i)));
  }
  return out;
}

}  // namespace flue::recon
