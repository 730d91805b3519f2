#include "reconstruction/texture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include <Eigen/Dense>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::recon {
namespace {

// `use(k, image)` for each keyframe of `keys` in order, the images loaded a
// few at a time in parallel (decoding is most of the cost; memory stays at a
// few images).
template <typename Use>
void ForEachImage(const std::vector<int>& keys, const ColourImageSource& images, Use&& use) {
  const std::size_t chunk = 2 * static_cast<std::size_t>(std::max(1, cv::getNumThreads()));
  std::vector<cv::Mat> loaded;
  std::vector<std::exception_ptr> failed;
  for (std::size_t begin = 0; begin < keys.size(); begin += chunk) {
    const std::size_t end = std::min(keys.size(), begin + chunk);
    loaded.assign(end - begin, cv::Mat());
    failed.assign(end - begin, nullptr);
    cv::parallel_for_(cv::Range(0, static_cast<int>(end - begin)), [&](const cv::Range& r) {
      for (int i = r.start; i < r.end; ++i) {
        const auto j = static_cast<std::size_t>(i);
        try {
          loaded[j] = images(keys[begin + j]);
        } catch (...) {
          failed[j] = std::current_exception();
        }
      }
    });
    for (std::size_t j = 0; j < loaded.size(); ++j) {
      if (failed[j]) std::rethrow_exception(failed[j]);
      use(keys[begin + j], loaded[j]);
    }
  }
}

// Projected area (px^2) of a face in a keyframe's cam0, 0 when it is not fully
// seen from the front.
double ProjectedArea(const io::Mesh& mesh, const Eigen::Vector3i& f, const Keyframe& k,
                     const io::Camera& cam0) {
  const Eigen::Isometry3d cam0_from_world = k.world_from_cam0.inverse();
  Eigen::Vector2d p[3];
  Eigen::Vector3d q[3];
  for (int c = 0; c < 3; ++c) {
    q[c] = cam0_from_world * mesh.vertices[static_cast<std::size_t>(f[c])].cast<double>();
    const auto pixel = q[c].z() > 0 ? cam0.Project(q[c]) : std::nullopt;
    if (!pixel || !cam0.Contains(*pixel)) return 0;
    p[c] = *pixel;
  }
  // Facing: the face's normal (faces face the axis) toward the camera.
  const Eigen::Vector3d normal = (q[1] - q[0]).cross(q[2] - q[0]);
  if (normal.dot(-q[0]) <= 0) return 0;
  const Eigen::Vector2d e1 = p[1] - p[0], e2 = p[2] - p[0];
  return 0.5 * std::abs(e1.x() * e2.y() - e1.y() * e2.x());
}

// The 8-bit BGR image at (x, y), bilinear, edges replicated (as cv::getRectSubPix
// does, without a Mat per texel).
cv::Vec3b Bilinear(const cv::Mat& image, double x, double y) {
  x = std::clamp(x, 0.0, image.cols - 1.0);
  y = std::clamp(y, 0.0, image.rows - 1.0);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const double fx = x - x0, fy = y - y0;
  const cv::Vec3b& a = image.at<cv::Vec3b>(y0, x0);
  const cv::Vec3b& b = image.at<cv::Vec3b>(y0, x1);
  const cv::Vec3b& c = image.at<cv::Vec3b>(y1, x0);
  const cv::Vec3b& d = image.at<cv::Vec3b>(y1, x1);
  cv::Vec3b out;
  for (int k = 0; k < 3; ++k)
    out[k] = cv::saturate_cast<uchar>((1 - fy) * ((1 - fx) * a[k] + fx * b[k]) +
                                      fy * ((1 - fx) * c[k] + fx * d[k]));
  return out;
}

// The image's colour (BGR) at a world point, nullopt where the keyframe does
// not see it or a channel is too dark or saturated to compare.
std::optional<Eigen::Vector3d> ColourAt(const cv::Mat& image, const Keyframe& k,
                                        const io::Camera& cam0, const Eigen::Vector3d& world) {
  const Eigen::Vector3d q = k.world_from_cam0.inverse() * world;
  if (q.z() <= 0) return std::nullopt;
  const auto pixel = cam0.Project(q);
  if (!pixel || !cam0.Contains(*pixel)) return std::nullopt;
  const cv::Vec3b c = Bilinear(image, pixel->x(), pixel->y());
  for (int i = 0; i < 3; ++i)
    if (c[i] < 8 || c[i] > 247) return std::nullopt;
  return Eigen::Vector3d(c[0], c[1], c[2]);
}

// One seam sample: the same wall point in keyframes a and b.
struct SeamSample {
  int a = 0, b = 0;
  Eigen::Vector3d colour_a, colour_b;
};

// The brightness step across seams, robust to the wall's own texture (a
// sample's two colours differ by the brick it lands on, too): per keyframe
// pair with at least 5 samples, per channel, exp(median of the log ratio) - 1
// in absolute value, the largest channel's; the median over pairs.
double MedianStep(const std::vector<SeamSample>& samples,
                  const std::vector<Eigen::Vector3d>& gain) {
  std::map<std::pair<int, int>, std::array<std::vector<double>, 3>> ratios;
  for (const SeamSample& s : samples) {
    const Eigen::Vector3d x = gain[static_cast<std::size_t>(s.a)].cwiseProduct(s.colour_a);
    const Eigen::Vector3d y = gain[static_cast<std::size_t>(s.b)].cwiseProduct(s.colour_b);
    auto& r = ratios[{s.a, s.b}];
    for (int c = 0; c < 3; ++c) r[static_cast<std::size_t>(c)].push_back(std::log(x[c] / y[c]));
  }
  const auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  std::vector<double> steps;
  for (auto& [pair, r] : ratios) {
    if (r[0].size() < 5) continue;
    double step = 0;
    for (auto& channel : r) step = std::max(step, std::abs(std::exp(median(channel)) - 1));
    steps.push_back(step);
  }
  return steps.empty() ? 0 : median(steps);
}

// Per channel, log gains x minimising sum over keyframe pairs that meet of
// n_ab (x_a - x_b - d_ab)^2 + prior sum x_k^2, d_ab the median over the pair's
// seam samples of log c_b - log c_a (n_ab of them): a median per pair, so the
// samples that land on a joint in one image and a brick in the other, or on a
// ladder's rung, do not pull the gains; then shifted so that their mean over
// keyframes on a seam is 0. Dense normal equations: keyframes number hundreds.
std::vector<Eigen::Vector3d> LevellingGains(const std::vector<SeamSample>& samples,
                                            std::size_t keyframes, double prior) {
  std::vector<Eigen::Vector3d> gain(keyframes, Eigen::Vector3d::Ones());
  if (samples.empty()) return gain;
  const auto n = static_cast<Eigen::Index>(keyframes);
  std::vector<bool> on_seam(keyframes, false);
  std::map<std::pair<int, int>, std::array<std::vector<double>, 3>> by_pair;
  for (const SeamSample& s : samples) {
    on_seam[static_cast<std::size_t>(s.a)] = on_seam[static_cast<std::size_t>(s.b)] = true;
    auto& d = by_pair[{s.a, s.b}];
    for (int c = 0; c < 3; ++c)
      d[static_cast<std::size_t>(c)].push_back(std::log(s.colour_b[c]) - std::log(s.colour_a[c]));
  }
  for (int c = 0; c < 3; ++c) {
    Eigen::MatrixXd A = prior * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
    for (auto& [pair, d] : by_pair) {
      std::vector<double>& v = d[static_cast<std::size_t>(c)];
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      const double median = v[v.size() / 2], w = static_cast<double>(v.size());
      const auto [a, b] = pair;  // x_a - x_b = median
      A(a, a) += w;
      A(b, b) += w;
      A(a, b) -= w;
      A(b, a) -= w;
      rhs(a) += w * median;
      rhs(b) -= w * median;
    }
    Eigen::VectorXd x = A.ldlt().solve(rhs);
    double mean = 0;
    int count = 0;
    for (Eigen::Index k = 0; k < n; ++k)
      if (on_seam[static_cast<std::size_t>(k)]) {
        mean += x(k);
        ++count;
      }
    mean /= std::max(1, count);
    for (Eigen::Index k = 0; k < n; ++k)
      gain[static_cast<std::size_t>(k)][c] =
          std::exp(on_seam[static_cast<std::size_t>(k)] ? x(k) - mean : 0.0);
  }
  return gain;
}

}  // namespace

std::string TextureOptions::Check() const {
  if (texels_per_cell < 2 || texels_per_cell > 256) return "texels per cell must be 2-256";
  if (!(level_prior > 0)) return "the levelling prior must be positive";
  return {};
}

TexturedWall TextureWall(const io::Mesh& mesh, const HeightFieldMeshSummary& grid,
                         const std::vector<Keyframe>& keyframes, const io::Camera& cam0,
                         const ColourImageSource& images, const TextureOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (grid.vertex_node.size() != mesh.vertices.size() || grid.face_cell.size() != mesh.faces.size())
    throw InputError("texture: the mesh and its grid summary do not belong together");
  const int k = o.texels_per_cell, columns = grid.grid_columns, rows = grid.grid_rows;
  TexturedWall out;
  out.atlas =
      cv::Mat(std::max(1, (rows - 1) * k), std::max(1, columns * k), CV_8UC3, cv::Scalar::all(128));
  const double width = columns * k, height = std::max(1, (rows - 1) * k);
  // The paper's rule, per face.
  out.face_keyframe.assign(mesh.faces.size(), -1);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    double best = 0;
    for (std::size_t kf = 0; kf < keyframes.size(); ++kf) {
      const double area = ProjectedArea(mesh, mesh.faces[f], keyframes[kf], cam0);
      if (area > best) {
        best = area;
        out.face_keyframe[f] = static_cast<int>(kf);
      }
    }
  }
  // Corners' texture coordinates: node (i, j) at (i k, j k) texels from the
  // bottom left; a cell in the last column reaches u = 1 rather than back to 0.
  out.face_uv.resize(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector2i node = grid.vertex_node[static_cast<std::size_t>(mesh.faces[f][c])];
      const int i = node.x() < grid.face_cell[f].x() ? node.x() + columns : node.x();
      out.face_uv[f][static_cast<std::size_t>(c)] = Eigen::Vector2f(
          static_cast<float>(i * k / width), static_cast<float>(node.y() * k / height));
    }
  // Texels, keyframe by keyframe so each image is decoded once.
  std::map<int, std::vector<std::size_t>> by_keyframe;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    if (out.face_keyframe[f] >= 0) by_keyframe[out.face_keyframe[f]].push_back(f);
  out.keyframe_gain.assign(keyframes.size(), Eigen::Vector3d::Ones());
  // Seam samples: the shared edge's midpoint seen from both faces' keyframes.
  struct Pending {
    int a, b;
    Eigen::Vector3d point;
  };
  std::vector<Pending> pending;
  std::map<int, std::vector<std::size_t>> by_end;  // keyframe -> pending samples it is in
  if (o.level_seams) {
    // Seams: the shared edge of two faces whose keyframes differ, sampled at
    // its midpoint in both images (sampled in the pass over the images below,
    // per keyframe pair end).
    std::map<std::pair<int, int>, int> face_at;  // (cell column, row) * 2 + triangle -> face
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      const Eigen::Vector2i cell = grid.face_cell[f];
      face_at[{cell.x(), cell.y() * 2 + static_cast<int>(f % 2)}] = static_cast<int>(f);
    }
    const auto edge_mid = [&](std::size_t f, std::size_t g) -> std::optional<Eigen::Vector3d> {
      int shared = 0;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c)
        for (int d = 0; d < 3; ++d)
          if (mesh.faces[f][c] == mesh.faces[g][d]) {
            sum += mesh.vertices[static_cast<std::size_t>(mesh.faces[f][c])].cast<double>();
            ++shared;
          }
      if (shared != 2) return std::nullopt;
      return sum / 2;
    };
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      if (out.face_keyframe[f] < 0) continue;
      const Eigen::Vector2i cell = grid.face_cell[f];
      const int tri = static_cast<int>(f % 2);
      // The lower-left triangle (0) meets its cell's upper-right one, the cell
      // to the left's and the one below's; looking one way only counts each
      // edge once.
      const std::pair<int, int> neighbours[] = {
          {cell.x(), cell.y() * 2 + 1 - tri},
          tri == 0 ? std::pair<int, int>{(cell.x() + columns - 1) % columns, cell.y() * 2 + 1}
                   : std::pair<int, int>{(cell.x() + 1) % columns, cell.y() * 2},
          tri == 0 ? std::pair<int, int>{cell.x(), (cell.y() - 1) * 2 + 1}
                   : std::pair<int, int>{cell.x(), (cell.y() + 1) * 2}};
      for (const auto& n : neighbours) {
        const auto it = face_at.find(n);
        if (it == face_at.end()) continue;
        const auto g = static_cast<std::size_t>(it->second);
        const int a = out.face_keyframe[f], b = out.face_keyframe[g];
        if (b < 0 || a >= b) continue;  // the same keyframe, or counted from the other side
        if (const auto mid = edge_mid(f, g)) pending.push_back({a, b, *mid});
      }
    }
    for (std::size_t i = 0; i < pending.size(); ++i) {
      by_end[pending[i].a].push_back(i);
      by_end[pending[i].b].push_back(i);
    }
  }
  // One pass over the images: each keyframe's seam samples, and its faces'
  // texels as the image has them. `owner` remembers whose a texel is, so the
  // levelling gains are applied afterwards (each image decoded once: the
  // demo sample's texture stage 6.2 -> 5.3 s).
  std::vector<std::optional<Eigen::Vector3d>> colour_a(pending.size()), colour_b(pending.size());
  cv::Mat owner(out.atlas.size(), CV_32S, cv::Scalar(-1));
  std::vector<int> used;
  for (const auto& entry : by_end) used.push_back(entry.first);
  for (const auto& entry : by_keyframe) used.push_back(entry.first);
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  ForEachImage(used, images, [&](int kf, const cv::Mat& image) {
    if (const auto it = by_end.find(kf); it != by_end.end())
      for (const std::size_t i : it->second) {
        const auto c =
            ColourAt(image, keyframes[static_cast<std::size_t>(kf)], cam0, pending[i].point);
        (pending[i].a == kf ? colour_a : colour_b)[i] = c;
      }
    const auto faces_it = by_keyframe.find(kf);
    if (faces_it == by_keyframe.end()) return;
    const std::vector<std::size_t>& faces = faces_it->second;
    const Eigen::Isometry3d cam0_from_world =
        keyframes[static_cast<std::size_t>(kf)].world_from_cam0.inverse();
    for (const std::size_t f : faces) {
      const Eigen::Vector3i& face = mesh.faces[f];
      Eigen::Vector3d v[3];
      Eigen::Vector2d uv[3];
      for (int c = 0; c < 3; ++c) {
        v[c] = cam0_from_world * mesh.vertices[static_cast<std::size_t>(face[c])].cast<double>();
        uv[c] = Eigen::Vector2d(out.face_uv[f][static_cast<std::size_t>(c)].x() * width,
                                (1 - out.face_uv[f][static_cast<std::size_t>(c)].y()) * height);
      }
      // Texels whose centre lies in the face's triangle in the atlas.
      const double area =
          (uv[1] - uv[0]).x() * (uv[2] - uv[0]).y() - (uv[2] - uv[0]).x() * (uv[1] - uv[0]).y();
      if (area == 0) continue;
      const int x0 = static_cast<int>(std::floor(std::min({uv[0].x(), uv[1].x(), uv[2].x()})));
      const int x1 = static_cast<int>(std::ceil(std::max({uv[0].x(), uv[1].x(), uv[2].x()})));
      const int y0 = static_cast<int>(std::floor(std::min({uv[0].y(), uv[1].y(), uv[2].y()})));
      const int y1 = static_cast<int>(std::ceil(std::max({uv[0].y(), uv[1].y(), uv[2].y()})));
      for (int y = std::max(0, y0); y < std::min(out.atlas.rows, y1); ++y)
        for (int x = x0; x < x1; ++x) {
          const Eigen::Vector2d t(x + 0.5, y + 0.5);
          double w[3];
          for (int c = 0; c < 3; ++c) {
            const Eigen::Vector2d& a = uv[(c + 1) % 3];
            const Eigen::Vector2d& b = uv[(c + 2) % 3];
            w[c] = ((b - a).x() * (t - a).y() - (t - a).x() * (b - a).y()) / area;
          }
          if (w[0] < -1e-9 || w[1] < -1e-9 || w[2] < -1e-9) continue;
          const Eigen::Vector3d p = w[0] * v[0] + w[1] * v[1] + w[2] * v[2];
          const auto pixel = cam0.Project(p);
          if (!pixel) continue;
          const int xx = ((x % out.atlas.cols) + out.atlas.cols) % out.atlas.cols;
          out.atlas.at<cv::Vec3b>(y, xx) = Bilinear(image, pixel->x(), pixel->y());
          owner.at<int>(y, xx) = kf;
        }
    }
  });
  if (o.level_seams) {
    std::vector<SeamSample> samples;
    for (std::size_t i = 0; i < pending.size(); ++i)
      if (colour_a[i] && colour_b[i])
        samples.push_back({pending[i].a, pending[i].b, *colour_a[i], *colour_b[i]});
    out.seam_samples = samples.size();
    out.seam_step_before = MedianStep(samples, out.keyframe_gain);
    out.keyframe_gain = LevellingGains(samples, keyframes.size(), o.level_prior);
    out.seam_step_after = MedianStep(samples, out.keyframe_gain);
  }
  // The levelling gains, on each texel by the keyframe it came from.
  for (int y = 0; y < out.atlas.rows; ++y) {
    const int* from = owner.ptr<int>(y);
    auto* texel = out.atlas.ptr<cv::Vec3b>(y);
    for (int x = 0; x < out.atlas.cols; ++x) {
      if (from[x] < 0) continue;
      const Eigen::Vector3d& gain = out.keyframe_gain[static_cast<std::size_t>(from[x])];
      for (int c = 0; c < 3; ++c) texel[x][c] = cv::saturate_cast<uchar>(texel[x][c] * gain[c]);
    }
  }
  return out;
}

void WriteTexturedObj(const std::string& base, const io::Mesh& mesh, const TexturedWall& texture) {
  const std::string name = std::filesystem::path(base).filename().string();
  if (!cv::imwrite(base + ".png", texture.atlas)) throw IoError(base + ".png: cannot write");
  std::ofstream mtl = io::OpenForWriting(base + ".mtl");
  mtl << "newmtl wall\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd " << name << ".png\n";
  io::CloseChecked(mtl, base + ".mtl");
  std::ofstream obj = io::OpenForWriting(base + ".obj");
  obj << "# flue fast reconstruction: textured wall\nmtllib " << name << ".mtl\nusemtl wall\n";
  for (const Eigen::Vector3f& v : mesh.vertices)
    obj << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& corners : texture.face_uv)
    for (const Eigen::Vector2f& t : corners) obj << "vt " << t.x() << ' ' << t.y() << '\n';
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    obj << 'f';
    for (int c = 0; c < 3; ++c) obj << ' ' << mesh.faces[f][c] + 1 << '/' << 3 * f + c + 1;
    obj << '\n';
  }
  io::CloseChecked(obj, base + ".obj");
}

}  // namespace flue::recon
