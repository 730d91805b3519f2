#include "reconstruction/deviation.h"

#include <cmath>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <opencv2/imgproc.hpp>

#include "io/error.h"

namespace flue::recon {

std::string DeviationOptions::Check() const {
  if (iterations < 0) return "smoothing iterations must not be negative";
  if (!(lambda > 0 && lambda <= 1)) return "smoothing lambda must be in (0, 1]";
  return {};
}

std::vector<double> DeviationLayer(const io::Mesh& mesh, const std::vector<double>& radial_m,
                                   const DeviationOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (radial_m.size() != mesh.vertices.size()) {
    throw InputError("deviation layer: " + std::to_string(radial_m.size()) +
                     " radial offsets for " + std::to_string(mesh.vertices.size()) + " vertices");
  }
  // OpenMesh gives the one-ring of every vertex, also across the seam.
  using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;
  TriMesh m;
  std::vector<TriMesh::VertexHandle> handles;
  handles.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices)
    handles.push_back(m.add_vertex(TriMesh::Point(v.x(), v.y(), v.z())));
  for (const Eigen::Vector3i& f : mesh.faces)
    m.add_face(handles[f[0]], handles[f[1]], handles[f[2]]);
  std::vector<std::vector<int>> ring(mesh.vertices.size());
  for (const TriMesh::VertexHandle v : m.vertices()) {
    for (const TriMesh::VertexHandle w : m.vv_range(v))
      ring[static_cast<std::size_t>(v.idx())].push_back(w.idx());
  }
  std::vector<double> smooth = radial_m, next(radial_m.size());
  for (int it = 0; it < o.iterations; ++it) {
    for (std::size_t i = 0; i < smooth.size(); ++i) {
      if (ring[i].empty()) {
        next[i] = smooth[i];
        continue;
      }
      double mean = 0;
      for (const int j : ring[i]) mean += smooth[static_cast<std::size_t>(j)];
      mean /= static_cast<double>(ring[i].size());
      next[i] = (1 - o.lambda) * smooth[i] + o.lambda * mean;
    }
    smooth.swap(next);
  }
  std::vector<double> deviation(radial_m.size());
  for (std::size_t i = 0; i < deviation.size(); ++i) deviation[i] = radial_m[i] - smooth[i];
  return deviation;
}

cv::Mat FalseColourDeviation(const cv::Mat& deviation_mm, double range_mm) {
  if (deviation_mm.type() != CV_32FC1 || deviation_mm.empty())
    throw InputError("deviation layer must be CV_32FC1");
  if (!(range_mm > 0)) throw InputError("false-colour range must be positive");
  constexpr int kLegend = 40;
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
  // Legend: the colour ramp and its three labels under the image.
  cv::Mat out(colour.rows + kLegend, std::max(colour.cols, 240), CV_8UC3, cv::Scalar::all(255));
  colour.copyTo(out(cv::Rect(0, 0, colour.cols, colour.rows)));
  const int bar_w = std::min(out.cols - 20, 400);
  cv::Mat ramp(1, bar_w, CV_8UC1);
  for (int i = 0; i < bar_w; ++i)
    ramp.at<uchar>(0, i) = static_cast<uchar>(255 * i / std::max(1, bar_w - 1));
  cv::Mat ramp_colour;
  cv::applyColorMap(ramp, ramp_colour, cv::COLORMAP_TURBO);
  cv::resize(ramp_colour, ramp_colour, cv::Size(bar_w, 12), 0, 0, cv::INTER_NEAREST);
  ramp_colour.copyTo(out(cv::Rect(10, colour.rows + 4, bar_w, 12)));
  const auto label = [&](const std::string& text, int x) {
    cv::putText(out, text, cv::Point(x, colour.rows + kLegend - 6), cv::FONT_HERSHEY_SIMPLEX, 0.4,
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

}  // namespace flue::recon
