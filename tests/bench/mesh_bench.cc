// The default mesher against pcl::Poisson (the paper's choice) on the same
// points: both times, their ratio and both accuracies against the simulated
// wall, in one run. Points: the fast map's dense stereo points of a simulated
// mock-up flight; normals for Poisson by PCL's normal estimation, oriented
// toward the keyframe camera that saw each point.
//
//   build/tests/bench/flue_bench_mesh [WIDTHxHEIGHT]   (default 640x400)

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/poisson.h>

#include "io/dataset.h"
#include "io/pose_file.h"
#include "io/stopwatch.h"
#include "reconstruction/fast_map.h"
#include "reconstruction/height_field_mesh.h"
#include "reconstruction/trajectory_error.h"
#include "simulation/chimney.h"
#include "simulation/simulator.h"

namespace {

using Clock = std::chrono::steady_clock;
}  // namespace

int main(int argc, char** argv) {
  using namespace flue;
  sim::SimulateOptions s;
  s.out_dir = (std::filesystem::temp_directory_path() / "flue_bench_mesh").string();
  std::filesystem::remove_all(s.out_dir);
  if (argc > 1)
    std::sscanf(argv[1], "%dx%d", &s.width, &s.height);
  else {
    s.width = 640;
    s.height = 400;
  }
  s.mesh_spacing_m = 0;
  sim::Simulate(s);
  io::DatasetOptions d;
  d.root = s.out_dir;
  const io::Dataset flight = io::LoadDataset(d);
  const io::Trajectory truth = io::ReadPoseFile(s.out_dir + "/ground_truth/trajectory.csv");
  const recon::FastMap map = recon::BuildFastMap(flight, {});

  // The map's frame to the true one, from the keyframes (Horn).
  const Eigen::Isometry3d cam0_from_body = flight.cameras[0].calibration.cam_from_body;
  std::vector<Eigen::Vector3d> estimate, reference;
  for (const recon::Keyframe& k : map.keyframes) {
    estimate.push_back((k.world_from_cam0 * cam0_from_body).translation());
    reference.push_back(truth.At(k.t_ns, 1'000'000'000).world_from_body.translation());
  }
  const Eigen::Isometry3d truth_from_map =
      recon::AbsoluteTrajectoryError(estimate, reference).truth_from_estimate;
  const sim::Chimney chimney(sim::PresetParams("mockup"), {});
  // Mean distance of a mesh's vertices to the true wall, radially, mm.
  const auto accuracy = [&](const std::vector<Eigen::Vector3d>& vertices) {
    double sum = 0;
    for (const Eigen::Vector3d& v : vertices) {
      const Eigen::Vector3d p = truth_from_map * v;
      const double theta = std::atan2(p.y(), p.x());
      const double r = chimney.PointAt(theta, std::clamp(p.z(), 0.0, 4.4)).head<2>().norm() +
                       chimney.Surface(theta, std::clamp(p.z(), 0.0, 4.4)).depth_m;
      sum += std::abs(p.head<2>().norm() - r);
    }
    return 1000 * sum / static_cast<double>(std::max<std::size_t>(1, vertices.size()));
  };

  std::vector<Eigen::Vector3d> points, eyes;
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> colours;
  for (const recon::Keyframe& k : map.keyframes)
    for (std::size_t i = 0; i < k.features.dense_cam0.size(); ++i) {
      points.push_back(k.world_from_cam0 * k.features.dense_cam0[i]);
      eyes.push_back(k.world_from_cam0.translation());
      colours.push_back(k.features.dense_rgb[i]);
    }
  std::printf("%zu keyframes, %zu dense stereo points\n", map.keyframes.size(), points.size());

  auto t = Clock::now();
  recon::HeightFieldMeshSummary hs;
  const io::Mesh ours = recon::HeightFieldMesh(points, colours, {}, &hs);
  const double ours_s = SecondsSince(t);
  std::vector<Eigen::Vector3d> ours_vertices;
  for (const Eigen::Vector3f& v : ours.vertices) ours_vertices.push_back(v.cast<double>());

  // pcl::Poisson on the same points, wall points only (as the height field
  // keeps), normals from PCL oriented toward each point's camera.
  const Eigen::Isometry3d chimney_from_world = hs.axis.ChimneyFromWorld();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<Eigen::Vector3d> cloud_eyes;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d c = chimney_from_world * points[i];
    if (std::abs(std::hypot(c.x(), c.y()) - hs.axis.RadiusAt(c.z())) > 0.3) continue;
    cloud->push_back(pcl::PointXYZ(static_cast<float>(points[i].x()),
                                   static_cast<float>(points[i].y()),
                                   static_cast<float>(points[i].z())));
    cloud_eyes.push_back(eyes[i]);
  }
  t = Clock::now();
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud(cloud);
  estimation.setSearchMethod(
      pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  estimation.setKSearch(20);
  pcl::PointCloud<pcl::Normal> normals;
  estimation.compute(normals);
  pcl::PointCloud<pcl::PointNormal>::Ptr oriented(new pcl::PointCloud<pcl::PointNormal>);
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    pcl::PointNormal p;
    p.x = (*cloud)[i].x;
    p.y = (*cloud)[i].y;
    p.z = (*cloud)[i].z;
    Eigen::Vector3f n = normals[i].getNormalVector3fMap();
    if (!n.allFinite()) continue;
    const Eigen::Vector3f to_eye = cloud_eyes[i].cast<float>() - p.getVector3fMap();
    if (n.dot(to_eye) < 0) n = -n;
    p.normal_x = n.x();
    p.normal_y = n.y();
    p.normal_z = n.z();
    oriented->push_back(p);
  }
  const double normals_s = SecondsSince(t);
  t = Clock::now();
  pcl::Poisson<pcl::PointNormal> poisson;
  poisson.setDepth(9);  // ~1.3 cm cells over the mock-up's 6 m bounding cube
  poisson.setInputCloud(oriented);
  pcl::PolygonMesh pcl_mesh;
  poisson.reconstruct(pcl_mesh);
  const double poisson_s = SecondsSince(t);
  pcl::PointCloud<pcl::PointXYZ> pcl_vertices;
  pcl::fromPCLPointCloud2(pcl_mesh.cloud, pcl_vertices);
  std::vector<Eigen::Vector3d> theirs;
  for (const pcl::PointXYZ& p : pcl_vertices) theirs.push_back(p.getVector3fMap().cast<double>());

  std::printf("height field: %zu vertices, %zu faces, %.3f s, mean distance %.1f mm\n",
              ours.vertices.size(), ours.faces.size(), ours_s, accuracy(ours_vertices));
  std::printf(
      "pcl::Poisson depth 9: %zu vertices, %zu faces, %.3f s (+ %.3f s normals), mean "
      "distance %.1f mm (closed surface, untrimmed)\n",
      theirs.size(), pcl_mesh.polygons.size(), poisson_s, normals_s, accuracy(theirs));
  std::printf("speed ratio pcl::Poisson / height field: %.1f (goal >= 10: %s)\n",
              poisson_s / ours_s, poisson_s / ours_s >= 10 ? "met" : "MISSED");
  std::filesystem::remove_all(s.out_dir);
  return 0;
}
