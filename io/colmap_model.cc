#include "io/colmap_model.h"

#include <filesystem>
#include <fstream>

#include "io/error.h"
#include "io/text_table.h"

namespace flue::io {
namespace {

// COLMAP's model name and parameters, principal point shifted to its convention.
std::string CameraLine(int id, const Camera& c) {
  const PinholeIntrinsics& k = c.intrinsics();
  std::string model;
  switch (c.model()) {
    case DistortionModel::kNone:
      model = "PINHOLE";
      break;
    case DistortionModel::kRadTan:
      model = "OPENCV";
      break;
    case DistortionModel::kEquidistant:
      model = "OPENCV_FISHEYE";
      break;
  }
  std::string line = std::to_string(id);
  line += ' ';
  line += model;
  line += ' ';
  line += std::to_string(c.width());
  line += ' ';
  line += std::to_string(c.height());
  for (const double v : {k.fx, k.fy, k.cx + 0.5, k.cy + 0.5}) {
    line += ' ';
    line += FormatDouble(v);
  }
  for (const double v : c.coeffs()) {
    line += ' ';
    line += FormatDouble(v);
  }
  return line;
}

}  // namespace

void WriteColmapText(const std::string& dir, const ColmapModel& m) {
  for (const ColmapImage& image : m.images) {
    std::string message = "COLMAP model: image ";
    message += image.name;
    if (image.camera < 0 || static_cast<std::size_t>(image.camera) >= m.cameras.size())
      throw InputError(message + " has no camera");
    for (const ColmapImage::Keypoint& k : image.keypoints)
      if (k.point >= static_cast<std::int64_t>(m.points.size()))
        throw InputError(message + " refers to a missing point");
  }
  for (const ColmapPoint& p : m.points)
    for (const ColmapPoint::Element& e : p.track)
      if (e.image < 0 || static_cast<std::size_t>(e.image) >= m.images.size() || e.keypoint < 0 ||
          static_cast<std::size_t>(e.keypoint) >=
              m.images[static_cast<std::size_t>(e.image)].keypoints.size())
        throw InputError("COLMAP model: a point's track refers to a missing image or keypoint");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(dir + ": cannot create: " + ec.message());

  std::ofstream cameras = OpenForWriting(dir + "/cameras.txt");
  cameras << "# Camera list with one line of data per camera:\n"
          << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
          << "# Number of cameras: " << m.cameras.size() << "\n";
  for (std::size_t i = 0; i < m.cameras.size(); ++i)
    cameras << CameraLine(static_cast<int>(i + 1), m.cameras[i]) << "\n";
  CloseChecked(cameras, dir + "/cameras.txt");

  std::size_t observations = 0;
  for (const ColmapPoint& p : m.points) observations += p.track.size();
  std::ofstream images = OpenForWriting(dir + "/images.txt");
  images << "# Image list with two lines of data per image:\n"
         << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
         << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
         << "# Number of images: " << m.images.size() << ", mean observations per image: "
         << (m.images.empty() ? 0.0 : static_cast<double>(observations) / m.images.size()) << "\n";
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    const ColmapImage& image = m.images[i];
    const Eigen::Quaterniond q(image.cam_from_world.linear());
    const Eigen::Vector3d t = image.cam_from_world.translation();
    images << i + 1;
    for (const double v : {q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z()})
      images << " " << FormatDouble(v);
    images << " " << image.camera + 1 << " " << image.name << "\n";
    // The POINTS2D line, empty when the image has no keypoints (COLMAP wants it).
    bool first = true;
    for (const ColmapImage::Keypoint& k : image.keypoints) {
      images << (first ? "" : " ") << FormatDouble(k.pixel.x() + 0.5) << " "
             << FormatDouble(k.pixel.y() + 0.5) << " " << (k.point < 0 ? -1 : k.point + 1);
      first = false;
    }
    images << "\n";
  }
  CloseChecked(images, dir + "/images.txt");

  std::ofstream points = OpenForWriting(dir + "/points3D.txt");
  points << "# 3D point list with one line of data per point:\n"
         << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
         << "# Number of points: " << m.points.size() << "\n";
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const ColmapPoint& p = m.points[i];
    points << i + 1 << " " << FormatDouble(p.position.x()) << " " << FormatDouble(p.position.y())
           << " " << FormatDouble(p.position.z()) << " " << int{p.rgb[0]} << " " << int{p.rgb[1]}
           << " " << int{p.rgb[2]} << " " << FormatDouble(p.error_px);
    for (const ColmapPoint::Element& e : p.track) points << " " << e.image + 1 << " " << e.keypoint;
    points << "\n";
  }
  CloseChecked(points, dir + "/points3D.txt");
}

}  // namespace flue::io
