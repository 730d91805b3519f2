#include "io/colmap_model.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unordered_map>
#include <unordered_set>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::io {
namespace {

std::string CameraLine(std::int64_t id, const Camera& c) {
  const ColmapCamera cc = ToColmapCamera(c);
  std::string line = std::to_string(id);
  line += ' ';
  line += cc.model;
  line += ' ';
  line += std::to_string(cc.width);
  line += ' ';
  line += std::to_string(cc.height);
  for (const double v : cc.params) {
    line += ' ';
    line += FormatDouble(v);
  }
  return line;
}

struct ModelLayout {
  const char* name;
  int params;
};
constexpr ModelLayout kModels[] = {
    {"SIMPLE_PINHOLE", 3},
    {"PINHOLE", 4},
    {"SIMPLE_RADIAL", 4},
    {"RADIAL", 5},
    {"OPENCV", 8},
    {"OPENCV_FISHEYE", 8},
    {"FULL_OPENCV", 12},
    {"FOV", 5},
    {"SIMPLE_RADIAL_FISHEYE", 4},
    {"RADIAL_FISHEYE", 5},
    {"THIN_PRISM_FISHEYE", 12},
};

}  // namespace

std::string ColmapModelName(int model_id) {
  return model_id >= 0 && model_id < static_cast<int>(std::size(kModels)) ? kModels[model_id].name
                                                                          : "";
}

int ColmapParameterCount(int model_id) {
  return model_id >= 0 && model_id < static_cast<int>(std::size(kModels)) ? kModels[model_id].params
                                                                          : 0;
}

ColmapCamera ToColmapCamera(const Camera& c) {
  ColmapCamera out;
  switch (c.model()) {
    case DistortionModel::kNone:
      out.model_id = 1;
      break;
    case DistortionModel::kRadTan:
      out.model_id = 4;
      break;
    case DistortionModel::kEquidistant:
      out.model_id = 5;
      break;
  }
  out.model = ColmapModelName(out.model_id);
  out.width = c.width();
  out.height = c.height();
  const PinholeIntrinsics& k = c.intrinsics();
  out.params = {k.fx, k.fy, k.cx + 0.5, k.cy + 0.5};
  out.params.insert(out.params.end(), c.coeffs().begin(), c.coeffs().end());
  return out;
}

Camera FromColmapCamera(const std::string& model, int width, int height,
                        const std::vector<double>& p) {
  struct Layout {
    bool one_focal;
    DistortionModel distortion;
  };
  static const std::unordered_map<std::string, Layout> kSupported = {
      {"SIMPLE_PINHOLE", {true, DistortionModel::kNone}},
      {"PINHOLE", {false, DistortionModel::kNone}},
      {"SIMPLE_RADIAL", {true, DistortionModel::kRadTan}},
      {"RADIAL", {true, DistortionModel::kRadTan}},
      {"OPENCV", {false, DistortionModel::kRadTan}},
      {"OPENCV_FISHEYE", {false, DistortionModel::kEquidistant}},
  };
  const auto it = kSupported.find(model);
  if (it == kSupported.end())
    throw InputError("camera model " + model +
                     " is not supported (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, "
                     "OPENCV_FISHEYE are)");
  int expected = 0;
  for (const ModelLayout& m : kModels)
    if (model == m.name) expected = m.params;
  if (static_cast<int>(p.size()) != expected)
    throw InputError(model + " takes " + std::to_string(expected) + " parameters, not " +
                     std::to_string(p.size()));
  for (const double v : p)
    if (!std::isfinite(v)) throw InputError(model + ": a parameter is not finite");
  const Layout& layout = it->second;
  PinholeIntrinsics k;
  std::size_t next = 0;
  k.fx = p[next++];
  k.fy = layout.one_focal ? k.fx : p[next++];
  k.cx = p[next++] - 0.5;  // COLMAP's pixel centres are at +0.5
  k.cy = p[next++] - 0.5;
  std::vector<double> coeffs(p.begin() + static_cast<std::ptrdiff_t>(next), p.end());
  if (layout.distortion == DistortionModel::kRadTan) coeffs.resize(4, 0.0);  // k1 [k2] -> radtan
  return Camera(width, height, k, layout.distortion, coeffs);
}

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
  if (!m.camera_ids.empty() && m.camera_ids.size() != m.cameras.size())
    throw InputError("COLMAP model: camera ids are given for some cameras only");
  const auto camera_id = [&](std::size_t i) {
    return m.camera_ids.empty() ? static_cast<std::int64_t>(i + 1) : m.camera_ids[i];
  };
  const auto image_id = [&](std::size_t i) {
    return m.images[i].id != 0 ? m.images[i].id : static_cast<std::int64_t>(i + 1);
  };
  {
    std::unordered_set<std::int64_t> cameras, images;
    for (std::size_t i = 0; i < m.cameras.size(); ++i)
      if (!cameras.insert(camera_id(i)).second)
        throw InputError("COLMAP model: camera id " + std::to_string(camera_id(i)) + " repeats");
    for (std::size_t i = 0; i < m.images.size(); ++i)
      if (!images.insert(image_id(i)).second)
        throw InputError("COLMAP model: image id " + std::to_string(image_id(i)) + " repeats");
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(dir + ": cannot create: " + ec.message());

  std::ofstream cameras = OpenForWriting(dir + "/cameras.txt");
  cameras << "# Camera list with one line of data per camera:\n"
          << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
          << "# Number of cameras: " << m.cameras.size() << "\n";
  for (std::size_t i = 0; i < m.cameras.size(); ++i)
    cameras << CameraLine(camera_id(i), m.cameras[i]) << "\n";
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
    images << image_id(i);
    for (const double v : {q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z()})
      images << " " << FormatDouble(v);
    images << " " << camera_id(static_cast<std::size_t>(image.camera)) << " " << image.name << "\n";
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
    for (const ColmapPoint::Element& e : p.track)
      points << " " << image_id(static_cast<std::size_t>(e.image)) << " " << e.keypoint;
    points << "\n";
  }
  CloseChecked(points, dir + "/points3D.txt");
}

namespace {

// One data line of a COLMAP text file, split on blanks, with its place.
class Fields {
 public:
  Fields(const std::string& path, const TextLine& line)
      : path_(path), number_(line.number), fields_(SplitFields(line.text, ' ')) {}
  std::size_t size() const { return fields_.size(); }
  std::string_view Text(std::size_t i) const { return fields_.at(i); }
  double Double(std::size_t i) const {
    const auto v = i < fields_.size() ? ParseDouble(fields_[i]) : std::nullopt;
    if (!v || !std::isfinite(*v)) Fail("field " + std::to_string(i + 1) + " is not a number");
    return *v;
  }
  std::int64_t Int(std::size_t i) const {
    const auto v = i < fields_.size() ? ParseInt64(fields_[i]) : std::nullopt;
    if (!v) Fail("field " + std::to_string(i + 1) + " is not an integer");
    return *v;
  }
  [[noreturn]] void Fail(const std::string& what) const {
    std::string message = path_;
    message += ':';
    message += std::to_string(number_);
    message += ": ";
    message += what;
    throw InputError(message);
  }

 private:
  std::string path_;
  int number_;
  std::vector<std::string_view> fields_;
};

// Data lines of one file: blank lines and '#' comments dropped. images.txt's
// POINTS2D lines may be empty, so its lines are kept whole (keep_blank).
std::vector<TextLine> DataLines(const std::string& content, bool keep_blank) {
  std::vector<TextLine> out;
  for (const TextLine& line : SplitLines(content)) {
    const std::string_view t = Trim(line.text);
    if (!t.empty() && t.front() == '#') continue;
    if (t.empty() && !keep_blank) continue;
    out.push_back(line);
  }
  return out;
}

Camera ParseCamera(const Fields& f) {
  std::vector<double> p;
  for (std::size_t i = 4; i < f.size(); ++i) p.push_back(f.Double(i));
  try {
    return FromColmapCamera(std::string(f.Text(1)), static_cast<int>(f.Int(2)),
                            static_cast<int>(f.Int(3)), p);
  } catch (const InputError& e) {
    f.Fail(e.what());
  }
}

}  // namespace

ColmapModel ReadColmapText(const std::string& dir) {
  ColmapModel m;
  std::unordered_map<std::int64_t, int> camera_index, image_index;
  std::unordered_map<std::int64_t, std::int64_t> point_index;

  const std::string cameras_path = dir + "/cameras.txt";
  const std::string cameras_text = ReadTextFile(cameras_path);  // the lines are views into it
  for (const TextLine& line : DataLines(cameras_text, false)) {
    const Fields f(cameras_path, line);
    if (f.size() < 4) f.Fail("a camera line is CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    if (!camera_index.emplace(f.Int(0), static_cast<int>(m.cameras.size())).second)
      f.Fail("camera id " + std::string(f.Text(0)) + " appears twice");
    m.cameras.push_back(ParseCamera(f));
    m.camera_ids.push_back(f.Int(0));
  }

  // Point ids are known only from points3D.txt: remember them per keypoint first.
  const std::string points_path = dir + "/points3D.txt";
  const std::string points_text = ReadTextFile(points_path);
  const std::vector<TextLine> point_lines = DataLines(points_text, false);
  for (const TextLine& line : point_lines) {
    const Fields f(points_path, line);
    if (f.size() < 8 || (f.size() - 8) % 2 != 0)
      f.Fail(
          "a point line is POINT3D_ID X Y Z R G B ERROR followed by (IMAGE_ID, POINT2D_IDX) pairs");
    if (!point_index.emplace(f.Int(0), static_cast<std::int64_t>(point_index.size())).second)
      f.Fail("point id " + std::string(f.Text(0)) + " appears twice");
  }

  const std::string images_path = dir + "/images.txt";
  const std::string images_text = ReadTextFile(images_path);
  const std::vector<TextLine> image_lines = DataLines(images_text, true);
  // Lines come in pairs; blank lines that are not a POINTS2D line are skipped.
  for (std::size_t i = 0; i < image_lines.size(); ++i) {
    if (Trim(image_lines[i].text).empty()) continue;
    const Fields f(images_path, image_lines[i]);
    if (f.size() != 10) f.Fail("an image line is IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    ColmapImage image;
    const Eigen::Quaterniond q(f.Double(1), f.Double(2), f.Double(3), f.Double(4));
    if (q.norm() < 1e-9) f.Fail("the rotation quaternion is zero");
    image.cam_from_world.linear() = q.normalized().toRotationMatrix();
    image.cam_from_world.translation() = Eigen::Vector3d(f.Double(5), f.Double(6), f.Double(7));
    const auto camera = camera_index.find(f.Int(8));
    if (camera == camera_index.end())
      f.Fail("camera id " + std::string(f.Text(8)) + " is not in cameras.txt");
    image.camera = camera->second;
    image.name = std::string(f.Text(9));
    image.id = f.Int(0);
    if (!image_index.emplace(f.Int(0), static_cast<int>(m.images.size())).second)
      f.Fail("image id " + std::string(f.Text(0)) + " appears twice");
    if (i + 1 >= image_lines.size()) f.Fail("the POINTS2D line after this image is missing");
    const Fields points(images_path, image_lines[++i]);
    if (points.size() % 3 != 0) points.Fail("POINTS2D are (X, Y, POINT3D_ID) triples");
    for (std::size_t k = 0; k < points.size(); k += 3) {
      ColmapImage::Keypoint kp;
      kp.pixel = Eigen::Vector2d(points.Double(k) - 0.5, points.Double(k + 1) - 0.5);
      const std::int64_t id = points.Int(k + 2);
      if (id != -1) {
        const auto p = point_index.find(id);
        if (p == point_index.end())
          points.Fail("point id " + std::to_string(id) + " is not in points3D.txt");
        kp.point = p->second;
      }
      image.keypoints.push_back(kp);
    }
    m.images.push_back(std::move(image));
  }

  for (const TextLine& line : point_lines) {
    const Fields f(points_path, line);
    ColmapPoint p;
    p.position = Eigen::Vector3d(f.Double(1), f.Double(2), f.Double(3));
    for (int c = 0; c < 3; ++c) {
      const std::int64_t v = f.Int(4 + static_cast<std::size_t>(c));
      if (v < 0 || v > 255) f.Fail("colour values are 0-255");
      p.rgb[c] = static_cast<std::uint8_t>(v);
    }
    p.error_px = f.Double(7);
    for (std::size_t k = 8; k < f.size(); k += 2) {
      const auto image = image_index.find(f.Int(k));
      if (image == image_index.end())
        f.Fail("image id " + std::string(f.Text(k)) + " is not in images.txt");
      const std::int64_t keypoint = f.Int(k + 1);
      if (keypoint < 0 || static_cast<std::size_t>(keypoint) >=
                              m.images[static_cast<std::size_t>(image->second)].keypoints.size())
        f.Fail("image " + std::string(f.Text(k)) + " has no keypoint " + std::to_string(keypoint));
      p.track.push_back({image->second, static_cast<int>(keypoint)});
    }
    m.points.push_back(std::move(p));
  }
  return m;
}

}  // namespace flue::io
