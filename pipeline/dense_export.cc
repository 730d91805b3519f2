#include "pipeline/dense_export.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>

#include "io/colmap_database.h"
#include "io/error.h"
#include "io/text_lines.h"

namespace flue::pipeline {
namespace fs = std::filesystem;
namespace {

void LinkOrCopy(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::remove(to, ec);
  fs::create_hard_link(from, to, ec);
  if (!ec) return;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) throw IoError(to.string() + ": cannot copy " + from.string() + ": " + ec.message());
}

std::string Joined(const std::vector<std::string>& names, std::size_t max) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < max; ++i) {
    if (i > 0) out += ", ";
    out += names[i];
  }
  if (names.size() > max) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}

}  // namespace

std::vector<PosedPair> SelectPairs(const io::Dataset& flight, int every_nth, const HeightBand& band,
                                   std::vector<std::string>* skipped) {
  std::vector<PosedPair> out;
  const Eigen::Isometry3d body_from_cam0 = flight.cameras[0].calibration.cam_from_body.inverse();
  for (std::size_t p = 0; p < flight.stereo_pairs.size();
       p += static_cast<std::size_t>(every_nth)) {
    const io::StereoPair& pair = flight.stereo_pairs[p];
    const io::PoseSample pose0 = flight.BodyPoseAtFrame(0, pair.frame0);
    const io::PoseSample pose1 = flight.BodyPoseAtFrame(1, pair.frame1);
    if (pose0.status != io::PoseLookup::kOk || pose1.status != io::PoseLookup::kOk) {
      if (skipped != nullptr)
        skipped->push_back(flight.cameras[pose0.status != io::PoseLookup::kOk ? 0 : 1].RelativePath(
            pose0.status != io::PoseLookup::kOk ? pair.frame0 : pair.frame1));
      continue;
    }
    const Eigen::Isometry3d world_from_cam0 = pose0.world_from_body * body_from_cam0;
    if (band.Contains(world_from_cam0.translation().z())) out.push_back({p, world_from_cam0});
  }
  return out;
}

std::vector<HeightBand> SplitIntoBands(const io::Dataset& flight, int bands, double overlap_m) {
  const std::vector<PosedPair> all = SelectPairs(flight, 1, {}, nullptr);
  if (all.empty()) throw InputError(flight.root + ": no stereo pair has a pose");
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const PosedPair& p : all) {
    lo = std::min(lo, p.world_from_cam0.translation().z());
    hi = std::max(hi, p.world_from_cam0.translation().z());
  }
  std::vector<HeightBand> out;
  const double step = (hi - lo) / bands;
  for (int k = 0; k < bands; ++k) {
    HeightBand b;
    b.min_m = k == 0 ? -std::numeric_limits<double>::infinity() : lo + k * step - overlap_m;
    b.max_m =
        k == bands - 1 ? std::numeric_limits<double>::infinity() : lo + (k + 1) * step + overlap_m;
    out.push_back(b);
  }
  return out;
}

DenseExport ExportFlight(const io::Dataset& flight, const std::string& workspace, int every_nth,
                         const HeightBand& band, const ProgressCallback& progress) {
  if (flight.cameras.size() < 2 || !flight.Rig())
    throw InputError(flight.root + ": the dense job needs the two calibrated cameras of the rig");
  if (flight.trajectory.empty())
    throw InputError(flight.root + ": the flight has no poses; give the known ones with --poses");
  if (every_nth < 1) throw InputError("every Nth pair: N must be at least 1");
  DenseExport out;
  for (int c = 0; c < 2; ++c) {
    out.model.cameras.push_back(flight.cameras[static_cast<std::size_t>(c)].calibration.camera);
    std::error_code ec;
    fs::create_directories(fs::path(workspace) / "images" / ("cam" + std::to_string(c)), ec);
    if (ec) throw IoError(workspace + "/images: cannot create: " + ec.message());
  }
  const std::vector<PosedPair> pairs = SelectPairs(flight, every_nth, band, &out.skipped);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    ReportProgress(progress, {"export", k, pairs.size()});
    const io::StereoPair& pair = flight.stereo_pairs[pairs[k].pair];
    for (int c = 0; c < 2; ++c) {
      const std::size_t frame = c == 0 ? pair.frame0 : pair.frame1;
      const io::CameraStream& stream = flight.cameras[static_cast<std::size_t>(c)];
      io::ColmapImage image;
      image.name = "cam" + std::to_string(c) + "/" +
                   fs::path(stream.frames.PathOf(frame)).filename().string();
      image.camera = c;
      image.cam_from_world =
          stream.calibration.cam_from_body *
          flight.BodyPoseAtFrame(static_cast<std::size_t>(c), frame).world_from_body.inverse();
      LinkOrCopy(stream.frames.PathOf(frame), fs::path(workspace) / "images" / image.name);
      out.model.images.push_back(image);
    }
  }
  ReportProgress(progress, {"export", pairs.size(), pairs.size()});
  if (out.model.images.size() < 4)
    throw InputError(flight.root + ": fewer than two stereo pairs with a pose to export (" +
                     std::to_string(out.skipped.size()) +
                     " frames without one: " + Joined(out.skipped, 5) + ")");
  io::WriteColmapText(workspace + "/sparse/export", out.model);
  return out;
}

io::ColmapModel ModelFromFastMap(const io::ColmapModel& exported, const io::ColmapModel& fast,
                                 double max_depth_m) {
  if (fast.points.empty()) throw InputError("the fast map has no 3D points");
  const auto centre = [](const io::ColmapImage& image) {
    return Eigen::Vector3d(image.cam_from_world.inverse().translation());
  };
  // The frame check: the map's images against the exported ones of the same
  // camera and file (the fast keyframes the export also holds), else against
  // the nearest exported centre.
  std::map<std::pair<int, std::string>, const io::ColmapImage*> by_file;
  for (const io::ColmapImage& image : exported.images)
    by_file[{image.camera, fs::path(image.name).filename().string()}] = &image;
  std::vector<double> same_file, nearest;
  for (const io::ColmapImage& image : fast.images) {
    const auto it = by_file.find({image.camera, fs::path(image.name).filename().string()});
    if (it != by_file.end()) same_file.push_back((centre(image) - centre(*it->second)).norm());
    double best = std::numeric_limits<double>::infinity();
    for (const io::ColmapImage& e : exported.images)
      best = std::min(best, (centre(image) - centre(e)).norm());
    nearest.push_back(best);
  }
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const bool by_name = !same_file.empty();
  const double off = fast.images.empty() ? 0 : median(by_name ? same_file : nearest);
  if (fast.images.empty() || off > (by_name ? 0.05 : 0.5))
    throw InputError("the fast map's cameras lie " + std::to_string(off) + " m from the export's " +
                     (by_name ? "same images" : "nearest images") +
                     " (median): it is not this flight's map, or the poses are not its "
                     "trajectory.tum");

  io::ColmapModel m = exported;
  for (io::ColmapImage& image : m.images) image.keypoints.clear();
  m.points.clear();
  std::vector<Eigen::Vector3d> centres;
  for (const io::ColmapImage& image : m.images) centres.push_back(centre(image));
  const double cos_limit = std::cos(70 * M_PI / 180);
  for (const io::ColmapPoint& p : fast.points) {
    Eigen::Vector3d seen_from = Eigen::Vector3d::Zero();
    for (const io::ColmapPoint::Element& e : p.track)
      seen_from +=
          (centre(fast.images[static_cast<std::size_t>(e.image)]) - p.position).normalized();
    if (seen_from.norm() < 1e-9) continue;
    seen_from.normalize();
    io::ColmapPoint point;
    point.position = p.position;
    point.rgb = p.rgb;
    point.error_px = p.error_px;
    std::vector<std::pair<int, Eigen::Vector2d>> seen;
    for (std::size_t i = 0; i < m.images.size(); ++i) {
      const Eigen::Vector3d ray = centres[i] - p.position;
      const double depth = ray.norm();
      if (depth > max_depth_m || ray.dot(seen_from) < cos_limit * depth) continue;
      const io::Camera& camera = m.cameras[static_cast<std::size_t>(m.images[i].camera)];
      const Eigen::Vector3d in_cam = m.images[i].cam_from_world * p.position;
      if (in_cam.z() <= 0.05) continue;
      const std::optional<Eigen::Vector2d> pixel = camera.Project(in_cam);
      if (!pixel || !camera.Contains(*pixel)) continue;
      // Far off the axis a lens model can fold back into the image: the pixel
      // must map back onto the ray.
      if ((camera.Unproject(*pixel).head<2>() - in_cam.head<2>() / in_cam.z()).norm() > 1e-3)
        continue;
      seen.emplace_back(static_cast<int>(i), *pixel);
    }
    if (seen.size() < 2) continue;
    const auto index = static_cast<std::int64_t>(m.points.size());
    for (const auto& [i, pixel] : seen) {
      io::ColmapImage& image = m.images[static_cast<std::size_t>(i)];
      point.track.push_back({i, static_cast<int>(image.keypoints.size())});
      image.keypoints.push_back({pixel, index});
    }
    m.points.push_back(std::move(point));
  }
  if (m.points.empty())
    throw InputError("no point of the fast map projects into two exported images");
  return m;
}

FastModelSummary WriteFastModel(const io::ColmapModel& exported, const std::string& fast_sparse_dir,
                                const std::string& out_dir, double max_depth_m) {
  io::ColmapModel model;
  try {
    model = ModelFromFastMap(exported, io::ReadColmapModel(fast_sparse_dir), max_depth_m);
  } catch (const InputError& e) {
    throw InputError(fast_sparse_dir + ": " + e.what());
  }
  io::WriteColmapText(out_dir, model);
  FastModelSummary s;
  s.points = model.points.size();
  s.images = model.images.size();
  for (const io::ColmapImage& image : model.images) s.observations += image.keypoints.size();
  return s;
}

io::ColmapModel KnownModel(const io::ColmapModel& exported, const std::string& database_path) {
  io::ColmapDatabase db(database_path);
  std::unordered_map<std::string, io::ColmapDatabaseImage> by_name;
  for (const io::ColmapDatabaseImage& image : db.Images()) by_name.emplace(image.name, image);
  std::vector<std::string> missing, featureless;
  io::ColmapModel known = exported;
  // Each database camera must hold one flue camera's images.
  std::map<std::int64_t, int> camera_of_id;
  for (io::ColmapImage& image : known.images) {
    const auto it = by_name.find(image.name);
    if (it == by_name.end()) {
      missing.push_back(image.name);
      continue;
    }
    if (it->second.keypoints == 0) featureless.push_back(image.name);
    image.id = it->second.id;
    const auto [at, inserted] = camera_of_id.emplace(it->second.camera_id, image.camera);
    if (!inserted && at->second != image.camera)
      throw InputError(database_path + ": database camera " + std::to_string(at->first) +
                       " holds images of two cameras (was feature_extractor run with "
                       "--ImageReader.single_camera_per_folder 1?)");
  }
  if (!missing.empty())
    throw InputError(database_path + ": " + std::to_string(missing.size()) +
                     " exported images are not in the database: " + Joined(missing, 5));
  if (!featureless.empty())
    throw InputError(database_path + ": no SIFT features in " + Joined(featureless, 5) +
                     " (a textureless, dark or blurred frame?)");
  known.camera_ids.assign(known.cameras.size(), 0);
  for (const auto& [id, camera] : camera_of_id) {
    db.SetCamera(id, known.cameras[static_cast<std::size_t>(camera)]);
    known.camera_ids[static_cast<std::size_t>(camera)] = id;
  }
  for (std::size_t c = 0; c < known.camera_ids.size(); ++c)
    if (known.camera_ids[c] == 0)
      throw InputError(database_path + ": no image of camera " + std::to_string(c) +
                       " is in the database");
  return known;
}

std::size_t WriteMatchPairs(const io::ColmapModel& model, const std::string& path, double depth_m,
                            int max_per_image) {
  const std::size_t n = model.images.size();
  std::vector<Eigen::Vector3d> look_at(n), axis(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Isometry3d world_from_cam = model.images[i].cam_from_world.inverse();
    axis[i] = world_from_cam.linear().col(2);
    look_at[i] = world_from_cam.translation() + depth_m * axis[i];
  }
  std::set<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i + 1 < n; i += 2) pairs.emplace(i, i + 1);  // stereo partners
  const double radius = depth_m;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<std::pair<double, std::size_t>> near;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double d = (look_at[i] - look_at[j]).norm();
      if (d < radius && axis[i].dot(axis[j]) > 0.5) near.emplace_back(d, j);
    }
    std::sort(near.begin(), near.end());
    for (std::size_t k = 0; k < near.size() && k < static_cast<std::size_t>(max_per_image); ++k)
      pairs.emplace(std::min(i, near[k].second), std::max(i, near[k].second));
  }
  std::ofstream out = io::OpenForWriting(path);
  for (const auto& [a, b] : pairs)
    out << model.images[a].name << " " << model.images[b].name << "\n";
  io::CloseChecked(out, path);
  return pairs.size();
}

}  // namespace flue::pipeline
