#include "reconstruction/vignetting.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Dense>
#include <Eigen/IterativeLinearSolvers>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "io/error.h"
#include "io/json_file.h"
#include "io/stopwatch.h"
#include "io/text_lines.h"

namespace flue::recon {

std::string VignettingFitOptions::Check() const {
  if (rows < 3 || cols < 3 || rows > 20 || cols > 20) return "control grid must be 3x3 to 20x20";
  if (huber_iterations < 0 || tukey_iterations < 0) return "IRLS iterations must not be negative";
  if (!(huber_k > 0 && tukey_c > 0 && smoothing >= 0)) return "robust constants must be positive";
  if (cg_max_iterations < 1) return "conjugate gradients need at least one iteration";
  return {};
}

namespace {

double Median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Grid cells (between neighbouring control points) with too few observations.
std::vector<std::string> SparseCells(const ThinPlateSpline& s,
                                     const std::vector<VignettingObservation>& obs, int min_count) {
  const int rows = s.rows() - 1, cols = s.cols() - 1;
  // Cells indexed row-major; the grid is at most 19 x 19.
  std::vector<int> count(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), 0);
  const auto cell = [cols](int r, int c) {
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) +
           static_cast<std::size_t>(c);
  };
  for (const VignettingObservation& o : obs) {
    const int c = std::clamp(static_cast<int>(o.pixel.x() / s.width() * cols), 0, cols - 1);
    const int r = std::clamp(static_cast<int>(o.pixel.y() / s.height() * rows), 0, rows - 1);
    ++count[cell(r, c)];
  }
  std::vector<std::string> sparse;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int n = count[cell(r, c)];
      if (n >= min_count) continue;
      const int x0 = s.width() * c / cols, x1 = s.width() * (c + 1) / cols;
      const int y0 = s.height() * r / rows, y1 = s.height() * (r + 1) / rows;
      sparse.push_back("pixels x " + std::to_string(x0) + "-" + std::to_string(x1) + ", y " +
                       std::to_string(y0) + "-" + std::to_string(y1) + ": " + std::to_string(n) +
                       " observation(s)");
    }
  }
  return sparse;
}

}  // namespace

VignettingModel FitVignetting(int width, int height, const std::vector<VignettingObservation>& obs,
                              const VignettingFitOptions& o, VignettingFitSummary* summary) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (width <= 0 || height <= 0) throw InputError("image size must be positive");
  if (obs.size() < 50) {
    throw InputError("vignetting needs observations of map points: got " +
                     std::to_string(obs.size()) +
                     " (at least 50); the camera saw too few tracked points");
  }
  const auto start = std::chrono::steady_clock::now();
  ThinPlateSpline spline(width, height, o.rows, o.cols);
  const auto n = static_cast<Eigen::Index>(obs.size());
  Eigen::MatrixXd design(n, spline.Parameters());
  Eigen::VectorXd target(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& ob = obs[static_cast<std::size_t>(k)];
    if (!std::isfinite(ob.scale) || ob.scale <= 0)
      throw InputError("an observation's scale is not a positive number");
    design.row(k) = spline.Row(ob.pixel.x(), ob.pixel.y());
    target[k] = ob.scale;
  }
  const Eigen::MatrixXd bending = o.smoothing * static_cast<double>(n) * spline.BendingEnergy();
  Eigen::VectorXd weights = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(spline.Parameters());
  x[spline.Parameters() - 3] =
      Median(std::vector<double>(target.data(), target.data() + n));  // a flat start
  VignettingFitSummary s;
  s.observations = obs.size();
  const int iterations = 1 + o.huber_iterations + o.tukey_iterations;
  for (int it = 0; it < iterations; ++it) {
    // Weighted normal equations; CG warm-started from the previous solution.
    const Eigen::MatrixXd weighted = design.transpose() * weights.asDiagonal();
    const Eigen::MatrixXd normal = weighted * design + bending;
    const Eigen::VectorXd rhs = weighted * target;
    Eigen::ConjugateGradient<Eigen::MatrixXd, Eigen::Lower | Eigen::Upper> cg;
    cg.setMaxIterations(o.cg_max_iterations);
    cg.setTolerance(o.cg_tolerance);
    cg.compute(normal);
    x = cg.solveWithGuess(rhs, x);
    s.cg_iterations += static_cast<int>(cg.iterations());
    if (it + 1 == iterations) break;
    const Eigen::VectorXd residual = target - design * x;
    std::vector<double> abs(static_cast<std::size_t>(n));
    for (Eigen::Index k = 0; k < n; ++k) abs[static_cast<std::size_t>(k)] = std::abs(residual[k]);
    s.robust_sigma = std::max(1e-9, 1.4826 * Median(abs));
    const bool tukey = it >= o.huber_iterations;
    for (Eigen::Index k = 0; k < n; ++k) {
      const double r = std::abs(residual[k]) / s.robust_sigma;
      if (tukey) {
        const double t = r / o.tukey_c;
        weights[k] = t < 1 ? (1 - t * t) * (1 - t * t) : 0.0;
      } else {
        weights[k] = r <= o.huber_k ? 1.0 : o.huber_k / r;
      }
    }
  }
  s.downweighted = static_cast<double>((weights.array() < 0.5).count()) / static_cast<double>(n);
  spline.SetParameters(x);
  s.extrapolated = SparseCells(spline, obs, o.min_observations_per_cell);
  s.seconds = SecondsSince(start);
  if (summary) *summary = s;
  return VignettingModel(std::move(spline));
}

VignettingModel::VignettingModel(ThinPlateSpline spline) : spline_(std::move(spline)) {
  const int w = spline_.width(), h = spline_.height();
  // The spline is smooth over hundreds of pixels: evaluate it every kStep pixels
  // and interpolate bilinearly (error far below a grey level), not 2.3 M times.
  constexpr int kStep = 8;
  const int nx = (w - 1) / kStep + 2, ny = (h - 1) / kStep + 2;
  cv::Mat coarse(ny, nx, CV_64FC1);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) coarse.at<double>(j, i) = spline_.Evaluate(i * kStep, j * kStep);
  }
  double lo = 0, hi = 0;
  cv::minMaxLoc(coarse, &lo, &hi);
  if (!(lo > 0)) {
    throw InputError(
        "the vignetting fit is not positive everywhere; too few or inconsistent observations");
  }
  min_f_ = lo;
  gain_.create(h, w, CV_32FC1);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const int j = v / kStep;
      const double b = static_cast<double>(v - j * kStep) / kStep;
      const double* r0 = coarse.ptr<double>(j);
      const double* r1 = coarse.ptr<double>(j + 1);
      auto* row = gain_.ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        const int i = u / kStep;
        const double a = static_cast<double>(u - i * kStep) / kStep;
        const double f =
            (1 - b) * ((1 - a) * r0[i] + a * r0[i + 1]) + b * ((1 - a) * r1[i] + a * r1[i + 1]);
        row[u] = static_cast<float>(f / lo);  // gain = f / min f = 1 / A
      }
    }
  });
  gain_.convertTo(gain_q8_, CV_16UC1, 256.0);
}

double VignettingModel::Attenuation(double u, double v) const {
  return min_f_ / spline_.Evaluate(u, v);
}

void VignettingModel::Apply(const cv::Mat& in, cv::Mat& out) const {
  if (in.depth() != CV_8U || in.rows != gain_.rows || in.cols != gain_.cols) {
    throw InputError("devignetting expects 8-bit images of " + std::to_string(gain_.cols) + "x" +
                     std::to_string(gain_.rows) + " px");
  }
  out.create(in.size(), in.type());
  const int channels = in.channels();
  cv::parallel_for_(cv::Range(0, in.rows), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const std::uint8_t* src = in.ptr<std::uint8_t>(v);
      std::uint8_t* dst = out.ptr<std::uint8_t>(v);
      const std::uint16_t* g = gain_q8_.ptr<std::uint16_t>(v);
      for (int u = 0; u < in.cols; ++u) {
        const std::uint32_t gain = g[u];
        for (int c = 0; c < channels; ++c) {
          const std::uint32_t value = (src[u * channels + c] * gain + 128) >> 8;
          dst[u * channels + c] = static_cast<std::uint8_t>(std::min<std::uint32_t>(value, 255));
        }
      }
    }
  });
}

namespace {

nlohmann::json ModelJson(const VignettingModel& model) {
  const ThinPlateSpline& s = model.spline();
  const Eigen::VectorXd& x = s.parameters();
  const Eigen::VectorXd c = s.Coefficients();
  return {{"model",
           "thin-plate spline f(u) = sum c_i phi(|u - d_i|) + v (1, u); phi = r^2 ln r; "
           "coordinates divided by the longer image side; attenuation = min f / f"},
          {"width", s.width()},
          {"height", s.height()},
          {"rows", s.rows()},
          {"cols", s.cols()},
          {"parameters", std::vector<double>(x.data(), x.data() + x.size())},
          {"coefficients", std::vector<double>(c.data(), c.data() + c.size())},
          {"affine", {x[x.size() - 3], x[x.size() - 2], x[x.size() - 1]}}};
}

VignettingModel ModelFromJson(const nlohmann::json& j, const std::string& place) {
  ThinPlateSpline s(j.at("width").get<int>(), j.at("height").get<int>(), j.at("rows").get<int>(),
                    j.at("cols").get<int>());
  const auto p = j.at("parameters").get<std::vector<double>>();
  if (static_cast<int>(p.size()) != s.Parameters()) {
    throw InputError(place + ": " + std::to_string(p.size()) + " parameters for a " +
                     std::to_string(s.rows()) + "x" + std::to_string(s.cols()) +
                     " grid (expected " + std::to_string(s.Parameters()) + ")");
  }
  s.SetParameters(Eigen::Map<const Eigen::VectorXd>(p.data(), static_cast<Eigen::Index>(p.size())));
  return VignettingModel(std::move(s));
}

}  // namespace

std::string VignettingJsonText(const VignettingModel& model) { return ModelJson(model).dump(); }

VignettingModel VignettingFromJsonText(const std::string& text, const std::string& place) {
  try {
    return ModelFromJson(nlohmann::json::parse(text), place);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(place + ": not a flue vignetting model: " + e.what());
  }
}

void WriteVignettingJson(const std::string& path, const VignettingModel& model) {
  io::WriteJsonFile(path, ModelJson(model));
}

VignettingModel ReadVignettingJson(const std::string& path) {
  return VignettingFromJsonText(io::ReadTextFile(path), path);
}

cv::Rect CentreCrop(int width, int height) {
  const int w = static_cast<int>(std::lround(width * 1775.0 / 1920.0));
  const int h = static_cast<int>(std::lround(height * 1100.0 / 1200.0));
  return {(width - w) / 2, (height - h) / 2, w, h};
}

}  // namespace flue::recon
