// flue dense beyond one machine: the bands' workspaces and their merge
// (declared in dense_job.h; docs/dense_cluster.md).

#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "io/error.h"
#include "io/json_file.h"
#include "io/mesh.h"
#include "pipeline/dense_job.h"

namespace flue::pipeline {
namespace fs = std::filesystem;

std::string BandText(const HeightBand& b) {
  if (!std::isfinite(b.min_m) && !std::isfinite(b.max_m)) return "all heights";
  const auto text = [](double v) {
    return std::isfinite(v) ? std::to_string(std::lround(v * 1000)) + " mm" : std::string("any");
  };
  return "heights " + text(b.min_m) + " to " + text(b.max_m);
}

std::string BandWorkspace(const std::string& workspace, int band) {
  return workspace + "/band_" + std::to_string(band);
}

std::string MergeDenseBands(const std::string& workspace, int bands, double overlap_m,
                            const std::string& mesh_file) {
  struct Band {
    double min_m = -std::numeric_limits<double>::infinity();
    double max_m = std::numeric_limits<double>::infinity();
  };
  std::vector<Band> limits(static_cast<std::size_t>(bands));
  for (int k = 1; k <= bands; ++k) {
    const std::string path = BandWorkspace(workspace, k) + "/summary.json";
    if (!fs::exists(path))
      throw Error("merging the dense bands: band " + std::to_string(k) + " has no " + path +
                  " (run it with --band " + std::to_string(k) + ")");
    const nlohmann::json j = io::ReadJsonFile(path);
    if (j.contains("band")) {
      const nlohmann::json& b = j["band"];
      Band& l = limits[static_cast<std::size_t>(k - 1)];
      if (!b["camera_min_z_m"].is_null()) l.min_m = b["camera_min_z_m"].get<double>();
      if (!b["camera_max_z_m"].is_null()) l.max_m = b["camera_max_z_m"].get<double>();
    }
  }
  io::Mesh mesh, cloud;
  nlohmann::json summary;
  for (int k = 1; k <= bands; ++k) {
    // Band k keeps heights from the middle of its overlap with band k - 1 to
    // the middle of its overlap with band k + 1.
    const std::size_t i = static_cast<std::size_t>(k - 1);
    const double lo = k == 1 ? -std::numeric_limits<double>::infinity()
                             : 0.5 * (limits[i].min_m + limits[i - 1].max_m);
    const double hi = k == bands ? std::numeric_limits<double>::infinity()
                                 : 0.5 * (limits[i].max_m + limits[i + 1].min_m);
    const std::string dir = BandWorkspace(workspace, k) + "/";
    const io::Mesh band_mesh = io::ReadPly(dir + mesh_file);
    std::vector<int> index(band_mesh.vertices.size(), -1);
    std::size_t faces = 0;
    for (const Eigen::Vector3i& f : band_mesh.faces) {
      const double z = (band_mesh.vertices[static_cast<std::size_t>(f[0])].z() +
                        band_mesh.vertices[static_cast<std::size_t>(f[1])].z() +
                        band_mesh.vertices[static_cast<std::size_t>(f[2])].z()) /
                       3;
      if (z < lo || z >= hi) continue;
      Eigen::Vector3i g;
      for (int c = 0; c < 3; ++c) {
        const auto v = static_cast<std::size_t>(f[c]);
        if (index[v] < 0) {
          index[v] = static_cast<int>(mesh.vertices.size());
          mesh.vertices.push_back(band_mesh.vertices[v]);
          if (!band_mesh.colors.empty()) mesh.colors.push_back(band_mesh.colors[v]);
        }
        g[c] = index[v];
      }
      mesh.faces.push_back(g);
      ++faces;
    }
    const io::Mesh band_cloud = io::ReadPly(dir + "dense/fused.ply");
    std::size_t points = 0;
    for (std::size_t v = 0; v < band_cloud.vertices.size(); ++v) {
      const double z = band_cloud.vertices[v].z();
      if (z < lo || z >= hi) continue;
      cloud.vertices.push_back(band_cloud.vertices[v]);
      if (!band_cloud.normals.empty()) cloud.normals.push_back(band_cloud.normals[v]);
      if (!band_cloud.colors.empty()) cloud.colors.push_back(band_cloud.colors[v]);
      ++points;
    }
    summary["bands"].push_back({{"band", k},
                                {"keeps_z_m",
                                 {std::isfinite(lo) ? nlohmann::json(lo) : nlohmann::json(),
                                  std::isfinite(hi) ? nlohmann::json(hi) : nlohmann::json()}},
                                {"faces", faces},
                                {"fused_points", points}});
  }
  if (!mesh.colors.empty() && mesh.colors.size() != mesh.vertices.size()) mesh.colors.clear();
  fs::create_directories(workspace + "/dense");
  // Two array tasks may finish together: each file appears whole or not at all.
  for (const auto& [name, m] :
       {std::pair<std::string, const io::Mesh*>{mesh_file, &mesh}, {"dense/fused.ply", &cloud}}) {
    const std::string path = workspace + "/" + name;
    io::WritePly(path + ".tmp", *m);
    fs::rename(path + ".tmp", path);
  }
  summary["overlap_m"] = overlap_m;
  summary["mesh"] = {
      {"path", mesh_file}, {"vertices", mesh.vertices.size()}, {"faces", mesh.faces.size()}};
  summary["fused_points"] = cloud.vertices.size();
  io::WriteJsonFile(workspace + "/summary.json", summary);
  return workspace + "/summary.json";
}

}  // namespace flue::pipeline
