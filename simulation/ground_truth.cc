#include "simulation/ground_truth.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/defects_file.h"
#include "io/error.h"
#include "io/json_file.h"
#include "io/text_lines.h"

namespace flue::sim {

io::Mesh WallMesh(const Chimney& chimney, double spacing_m, const ProgressCallback& progress) {
  const auto& p = chimney.params();
  const double z_mid = (p.z_min_m + p.z_max_m) / 2;
  const auto n_theta =
      static_cast<int>(std::lround(2 * M_PI * chimney.MeanRadius(z_mid) / spacing_m));
  const auto n_z = static_cast<int>(std::lround((p.z_max_m - p.z_min_m) / spacing_m)) + 1;
  io::Mesh mesh;
  mesh.vertices.resize(static_cast<std::size_t>(n_theta) * n_z);
  mesh.colors.resize(mesh.vertices.size());
  // Rows in parallel, 64 at a time with progress between.
  constexpr int kRowsPerStep = 64;
  for (int j0 = 0; j0 < n_z; j0 += kRowsPerStep) {
    cv::parallel_for_(cv::Range(j0, std::min(n_z, j0 + kRowsPerStep)), [&](const cv::Range& rows) {
      for (int j = rows.start; j < rows.end; ++j) {
        const double z = p.z_min_m + (p.z_max_m - p.z_min_m) * j / (n_z - 1);
        for (int i = 0; i < n_theta; ++i) {
          const double theta = 2 * M_PI * i / n_theta;
          const WallSample s = chimney.Surface(theta, z);
          const double r = chimney.BaseRadius(theta, z) + s.depth_m;
          const std::size_t k = static_cast<std::size_t>(j) * n_theta + i;
          mesh.vertices[k] =
              Eigen::Vector3f(static_cast<float>(r * std::cos(theta)),
                              static_cast<float>(r * std::sin(theta)), static_cast<float>(z));
          const Eigen::Vector3f c = (s.albedo * 255.0f).cwiseMin(255.0f);
          mesh.colors[k] = c.cast<std::uint8_t>();
        }
      }
    });
    ReportProgress(progress, {"ground truth mesh", static_cast<std::size_t>(j0),
                              static_cast<std::size_t>(n_z)});
  }
  mesh.faces.reserve(2 * static_cast<std::size_t>(n_theta) * (n_z - 1));
  for (int j = 0; j + 1 < n_z; ++j) {
    for (int i = 0; i < n_theta; ++i) {
      const int a = j * n_theta + i, b = j * n_theta + (i + 1) % n_theta;
      const int c = a + n_theta, d = b + n_theta;
      mesh.faces.emplace_back(a, c, b);  // normal toward the axis
      mesh.faces.emplace_back(b, c, d);
    }
  }
  return mesh;
}

void WriteDefectsJson(const std::string& path, const Chimney& chimney) {
  io::DefectsFile file;
  file.frame =
      "chimney frame: origin on the axis at the floor, z up; theta counter-clockwise from +x seen "
      "from above; u = theta * mean_radius(z) (arc length at the fitted radius), v = z";
  for (const Defect& d : chimney.defects()) {
    const double theta = d.centre.x(), z = d.centre.y();
    const double radius = chimney.MeanRadius(z);
    io::DefectEntry& e = file.defects.emplace_back();
    e.id = d.id;
    e.position_m = chimney.PointAt(theta, z);
    e.fields = {
        {"type", ToString(d.type)},
        {"theta_deg", theta * 180 / M_PI},
        {"u_m", theta * radius},
        {"v_m", z},
        {"size_m", {(d.theta_max - d.theta_min) * radius, d.z_max - d.z_min}},
        {"depth_mm", d.depth_m * 1000},
    };
    if (d.type == DefectType::kCrack) {
      e.fields["width_mm"] = d.width_m * 1000;
      for (const Eigen::Vector2d& q : d.polyline)
        e.fields["polyline_uv_m"].push_back({q.x(), q.y()});
    }
  }
  io::WriteDefectsFile(path, file);
}

void WriteVignetting(const std::string& dir, const std::vector<Vignetting>& models, int width,
                     int height) {
  nlohmann::json j;
  j["model"] =
      "V(r) = 1 + k1 r^2 + k2 r^4 + k3 r^6, r = |(u, v) - (cx, cy)| / norm_px; observed = V * "
      "irradiance";
  for (std::size_t i = 0; i < models.size(); ++i) {
    const Vignetting& v = models[i];
    const std::string name = "cam" + std::to_string(i);
    j[name] = {{"k1", v.k1}, {"k2", v.k2},           {"k3", v.k3},     {"cx", v.cx},
               {"cy", v.cy}, {"norm_px", v.norm_px}, {"width", width}, {"height", height}};
    cv::Mat gain16;
    v.GainImage(width, height).convertTo(gain16, CV_16UC1, 65535.0);
    std::string png = dir;
    png += "/vignetting_" + name + ".png";
    if (!cv::imwrite(png, gain16)) throw IoError(png + ": cannot write");
  }
  io::WriteJsonFile(dir + "/vignetting.json", j);
}

}  // namespace flue::sim
