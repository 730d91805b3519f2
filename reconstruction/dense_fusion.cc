#include "reconstruction/dense_fusion.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <thread>
#include <unordered_map>

#include "io/error.h"
#include "io/stopwatch.h"

namespace flue::recon {
namespace {

struct View {
  cv::Mat depth_m;  // rectified cam0
  cv::Mat colour;
  Eigen::Isometry3d world_from_rect0;
};

struct Cell {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
  int count = 0;
};

std::int64_t CellKey(const Eigen::Vector3d& p, double voxel) {
  const Eigen::Vector3d c = (p / voxel).array().floor();
  // 21 bits per axis: +-1M cells, +-4 km at 4 mm.
  const auto part = [](double v) {
    return static_cast<std::int64_t>(static_cast<std::int64_t>(v) + (1 << 20)) & 0x1FFFFF;
  };
  return part(c.x()) | part(c.y()) << 21 | part(c.z()) << 42;
}

// Depth at the pixel nearest `pixel`, NaN outside.
float DepthAt(const cv::Mat& depth, const Eigen::Vector2d& pixel) {
  const int x = static_cast<int>(std::lround(pixel.x())),
            y = static_cast<int>(std::lround(pixel.y()));
  if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) return std::nanf("");
  return depth.at<float>(y, x);
}

}  // namespace

std::string DenseFusionOptions::Check() const {
  if (const std::string e = stereo.Check(); !e.empty()) return e;
  if (stride_px < 1) return "stride must be at least 1 px";
  if (neighbours < 1) return "at least 1 neighbouring view checks a depth";
  if (min_consistent < 1 || min_consistent > 2 * neighbours)
    return "consistent views must be 1 to 2 x neighbours";
  if (!(max_relative_error > 0 && max_relative_error < 0.5))
    return "relative depth error must be in (0, 0.5)";
  if (normal_step_px < 1) return "normal step must be at least 1 px";
  if (!(max_incidence_deg > 0 && max_incidence_deg < 90)) return "incidence must be in (0, 90) deg";
  if (!(voxel_m >= 0)) return "voxel size must not be negative";
  if (threads < 1) return "at least one thread";
  return {};
}

io::Mesh FuseStereoDepth(const io::StereoRig& rig,
                         const std::vector<Eigen::Isometry3d>& world_from_cam0,
                         const StereoPairSource& images, const DenseFusionOptions& o,
                         const ProgressCallback& progress, DenseFusionSummary* summary) {
  if (const std::string e = o.Check(); !e.empty()) throw InputError("dense fusion: " + e);
  const std::size_t n = world_from_cam0.size();
  if (n < 2)
    throw InputError("dense fusion needs at least 2 stereo pairs, got " + std::to_string(n));
  // Every input pixel gets a depth: the edges of a flight's coverage are seen
  // by no other view that could fill them in.
  io::RectificationOptions rectification;
  rectification.cover_input = true;
  const io::StereoRectification rect = io::RectifyStereo(rig, rectification);
  const io::Camera& camera = rect.rectified;
  const Eigen::Matrix3d cam0_from_rect0 = rect.rect0_from_cam0.transpose();
  DenseFusionSummary s;
  s.views = n;
  std::map<std::size_t, View> window;
  std::size_t computed = 0;  // views [0, computed) have had their depth map
  // Depth maps of views [computed, end), `threads` at a time.
  const auto compute_until = [&](std::size_t end) {
    const auto start = SteadyClock::now();
    while (computed < end) {
      const std::size_t batch =
          std::min<std::size_t>(end - computed, static_cast<std::size_t>(o.threads));
      std::vector<View> views(batch);
      std::vector<std::exception_ptr> errors(batch);
      const auto work = [&](std::size_t b) {
        try {
          const std::size_t i = computed + b;
          const auto [image0, image1] = images(i);
          RectifiedDepth d = ComputeRectifiedDepth(image0, image1, rig, rect, o.stereo);
          views[b].depth_m = d.depth_m;
          views[b].colour = d.colour;
          views[b].world_from_rect0 = world_from_cam0[i];
          views[b].world_from_rect0.linear() = world_from_cam0[i].linear() * cam0_from_rect0;
        } catch (...) {
          errors[b] = std::current_exception();
        }
      };
      std::vector<std::thread> threads;
      for (std::size_t b = 1; b < batch; ++b) threads.emplace_back(work, b);
      work(0);
      for (std::thread& t : threads) t.join();
      for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
      for (std::size_t b = 0; b < batch; ++b) window[computed + b] = std::move(views[b]);
      computed += batch;
    }
    s.seconds_depth += SecondsSince(start);
  };

  std::unordered_map<std::int64_t, Cell> cells;
  std::vector<Eigen::Vector3f> points, normals;
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> colours;
  const double cos_incidence = std::cos(o.max_incidence_deg * M_PI / 180);
  const int k = o.neighbours, step = o.normal_step_px;
  for (std::size_t i = 0; i < n; ++i) {
    ReportProgress(progress, {"dense stereo", i, n});
    compute_until(std::min(n, i + static_cast<std::size_t>(k) + 1));
    const auto fusion_start = SteadyClock::now();
    const View& v = window.at(i);
    const cv::Mat& depth = v.depth_m;
    const auto point_at = [&](int x, int y) -> std::optional<Eigen::Vector3d> {
      if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) return std::nullopt;
      const float z = depth.at<float>(y, x);
      if (!std::isfinite(z)) return std::nullopt;
      return camera.Unproject(Eigen::Vector2d(x, y)) * static_cast<double>(z);
    };
    std::vector<const View*> others;
    for (std::size_t j = i >= static_cast<std::size_t>(k) ? i - k : 0; j <= std::min(n - 1, i + k);
         ++j)
      if (j != i) others.push_back(&window.at(j));
    std::vector<Eigen::Isometry3d> rect_from_world;
    for (const View* w : others) rect_from_world.push_back(w->world_from_rect0.inverse());
    for (int y = 0; y < depth.rows; y += o.stride_px)
      for (int x = 0; x < depth.cols; x += o.stride_px) {
        const auto p = point_at(x, y);
        if (!p) continue;
        ++s.depth_pixels;
        const auto px = point_at(x + step, y), mx = point_at(x - step, y);
        const auto py = point_at(x, y + step), my = point_at(x, y - step);
        if (!px || !mx || !py || !my) continue;
        Eigen::Vector3d normal = (*px - *mx).cross(*py - *my);
        if (normal.norm() < 1e-12) continue;
        normal.normalize();
        if (normal.dot(*p) > 0) normal = -normal;  // toward the camera
        if (-normal.dot(p->normalized()) < cos_incidence) continue;
        // The depth is kept where neighbouring views agree with it, and the
        // point becomes the mean of its own and their measurements (each
        // moved along that view's ray to its depth): the noise of single
        // depth maps, 0.15 px of disparity on the mock-up, averages down.
        Eigen::Vector3d world = v.world_from_rect0 * *p;
        Eigen::Vector3d sum = world;
        int agree = 0;
        for (std::size_t j = 0; j < others.size(); ++j) {
          const Eigen::Vector3d q = rect_from_world[j] * world;
          if (q.z() <= 0) continue;
          const auto pixel = camera.Project(q);
          if (!pixel) continue;
          const float d = DepthAt(others[j]->depth_m, *pixel);
          if (!std::isfinite(d) || std::abs(d - q.z()) > o.max_relative_error * q.z()) continue;
          ++agree;
          sum += others[j]->world_from_rect0 * (q * (static_cast<double>(d) / q.z()));
        }
        if (agree < o.min_consistent) continue;
        world = sum / (agree + 1);
        ++s.consistent;
        Eigen::Vector3d rgb;
        if (v.colour.channels() == 3) {
          const cv::Vec3b c = v.colour.at<cv::Vec3b>(y, x);
          rgb = Eigen::Vector3d(c[2], c[1], c[0]);
        } else {
          rgb = Eigen::Vector3d::Constant(v.colour.at<std::uint8_t>(y, x));
        }
        const Eigen::Vector3d world_normal = v.world_from_rect0.linear() * normal;
        if (o.voxel_m > 0) {
          Cell& c = cells[CellKey(world, o.voxel_m)];
          c.position += world;
          c.normal += world_normal;
          c.rgb += rgb;
          ++c.count;
        } else {
          points.push_back(world.cast<float>());
          normals.push_back(world_normal.cast<float>());
          colours.push_back(rgb.array().round().cast<std::uint8_t>());
        }
      }
    if (i >= static_cast<std::size_t>(k)) window.erase(i - k);
    s.seconds_fusion += SecondsSince(fusion_start);
  }
  io::Mesh cloud;
  if (o.voxel_m > 0) {
    cloud.vertices.reserve(cells.size());
    for (const auto& [key, c] : cells) {
      const double w = 1.0 / c.count;
      cloud.vertices.push_back((c.position * w).cast<float>());
      const Eigen::Vector3d normal = c.normal.norm() > 0 ? c.normal.normalized() : c.normal;
      cloud.normals.push_back(normal.cast<float>());
      cloud.colors.push_back((c.rgb * w).array().round().cast<std::uint8_t>());
    }
  } else {
    cloud.vertices = std::move(points);
    cloud.normals = std::move(normals);
    cloud.colors = std::move(colours);
  }
  s.fused = cloud.vertices.size();
  ReportProgress(progress, {"dense stereo", n, n});
  if (summary != nullptr) *summary = s;
  return cloud;
}

}  // namespace flue::recon
