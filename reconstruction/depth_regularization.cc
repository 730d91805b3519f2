#include "reconstruction/depth_regularization.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <opencv2/core.hpp>

#include "io/error.h"

namespace flue::recon {

DepthMap DepthMapFromSeeds(const DepthFilter& filter, bool converged_only) {
  const int w = filter.BlocksX(), h = filter.BlocksY();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  DepthMap m;
  m.depth = cv::Mat(h, w, CV_32F, cv::Scalar(nan));
  m.sigma2 = cv::Mat(h, w, CV_32F, cv::Scalar(nan));
  m.confidence = cv::Mat::zeros(h, w, CV_32F);
  m.converged = cv::Mat::zeros(h, w, CV_8U);
  m.pixel_x = cv::Mat(h, w, CV_32F, cv::Scalar(nan));
  m.pixel_y = cv::Mat(h, w, CV_32F, cv::Scalar(nan));
  const double threshold = filter.options().sigma_threshold;
  for (const DepthSeed& s : filter.seeds()) {
    if (s.dropped || s.updates == 0 || (converged_only && !s.converged)) continue;
    const double sigma2_ok = std::pow(threshold * s.mu, 2);
    m.depth.at<float>(s.block_y, s.block_x) = static_cast<float>(s.mu);
    m.sigma2.at<float>(s.block_y, s.block_x) = static_cast<float>(s.sigma2);
    m.confidence.at<float>(s.block_y, s.block_x) =
        static_cast<float>(s.InlierProbability() * std::min(1.0, sigma2_ok / s.sigma2));
    m.converged.at<std::uint8_t>(s.block_y, s.block_x) = s.converged ? 255 : 0;
    m.pixel_x.at<float>(s.block_y, s.block_x) = static_cast<float>(s.pixel.x());
    m.pixel_y.at<float>(s.block_y, s.block_x) = static_cast<float>(s.pixel.y());
  }
  return m;
}

std::string RegularizationOptions::Check() const {
  if (!(lambda > 0)) return "regularisation lambda must be positive";
  if (!(huber_eps_m >= 0)) return "Huber epsilon must not be negative";
  if (iterations < 1) return "regularisation needs at least one iteration";
  if (!(min_confidence >= 0 && min_confidence <= 1)) return "minimum confidence must be in [0, 1]";
  if (!(max_sigmas > 0)) return "the largest change in sigmas must be positive";
  return {};
}

RegularizationSummary RegularizeDepth(const RegularizationOptions& o, DepthMap& map) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const auto start = std::chrono::steady_clock::now();
  RegularizationSummary summary;
  const int w = map.depth.cols, h = map.depth.rows;
  const auto n = static_cast<std::size_t>(w) * h;
  const auto* f = map.depth.ptr<float>();
  const auto* conf = map.confidence.ptr<float>();
  // Unmeasured blocks start at the mean depth; with no data term they follow the smoothness.
  double mean = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(f[i])) {
      mean += f[i];
      ++summary.blocks_in;
    }
  }
  if (summary.blocks_in == 0) return summary;
  mean /= summary.blocks_in;
  std::vector<float> u(n), ubar(n), px(n, 0), py(n, 0), weight(n, 0), data(n);
  for (std::size_t i = 0; i < n; ++i) {
    data[i] = std::isfinite(f[i]) ? f[i] : static_cast<float>(mean);
    weight[i] = std::isfinite(f[i]) ? static_cast<float>(o.lambda) * conf[i] : 0.0f;
    u[i] = ubar[i] = data[i];
  }
  // Chambolle & Pock 2011, Alg. 1 with tau * sigma * L^2 = 1, L^2 = 8 (forward differences).
  const float tau = 1.0f / std::sqrt(8.0f), sigma = tau;
  const auto eps = static_cast<float>(o.huber_eps_m);
  for (int it = 0; it < o.iterations; ++it) {
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        const float gx = x + 1 < w ? ubar[i + 1] - ubar[i] : 0.0f;
        const float gy = y + 1 < h ? ubar[i + w] - ubar[i] : 0.0f;
        // Huber: the dual step of |.|_eps, then the projection onto the unit ball.
        float qx = (px[i] + sigma * gx) / (1 + sigma * eps);
        float qy = (py[i] + sigma * gy) / (1 + sigma * eps);
        const float norm = std::max(1.0f, std::hypot(qx, qy));
        px[i] = qx / norm;
        py[i] = qy / norm;
      }
    }
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        // div = -grad^T (backward differences with the borders of forward ones).
        const float dx = (x + 1 < w ? px[i] : 0.0f) - (x > 0 ? px[i - 1] : 0.0f);
        const float dy = (y + 1 < h ? py[i] : 0.0f) - (y > 0 ? py[i - w] : 0.0f);
        const float v = u[i] + tau * (dx + dy);
        // The proximal step of the weighted L1 data term: shrink towards f.
        const float t = tau * weight[i];
        const float d = v - data[i];
        const float next = d > t ? v - t : (d < -t ? v + t : data[i]);
        ubar[i] = 2 * next - u[i];
        u[i] = next;
      }
    }
  }
  auto* out = map.depth.ptr<float>();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto* sigma2 = map.sigma2.ptr<float>();
  for (std::size_t i = 0; i < n; ++i) {
    // The smoothing may denoise a block, not overrule it: an isolated depth (a hole's floor
    // seen through few seeds) that the smooth surface pulls away by more than max_sigmas
    // of its own filter's sigma is dropped, never replaced by its neighbours' depth.
    const bool keep = std::isfinite(f[i]) && conf[i] >= o.min_confidence &&
                      std::abs(u[i] - f[i]) <= o.max_sigmas * std::sqrt(sigma2[i]);
    out[i] = keep ? u[i] : nan;
    if (keep) ++summary.blocks_out;
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace flue::recon
