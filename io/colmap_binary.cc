// COLMAP's binary model, read as colmap/base/reconstruction.cc (3.x) writes it:
//   cameras.bin   u64 n; n x {u32 id, i32 model, u64 width, u64 height, f64 params[]}
//   images.bin    u64 n; n x {u32 id, f64 qw qx qy qz tx ty tz, u32 camera, name\0,
//                             u64 m; m x {f64 x, f64 y, u64 point3D_id (-1: none)}}
//   points3D.bin  u64 n; n x {u64 id, f64 x y z, u8 r g b, f64 error,
//                             u64 m; m x {u32 image, u32 point2D_idx}}
// all little-endian.

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <unordered_map>

#include "io/colmap_model.h"
#include "io/error.h"

namespace flue::io {
namespace {

static_assert(std::numeric_limits<double>::is_iec559, "COLMAP's doubles are IEEE 754");

class BinaryFile {
 public:
  explicit BinaryFile(std::string path) : path_(std::move(path)) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw IoError(path_ + ": cannot open");
    data_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  template <typename T>
  T Read() {
    Need(sizeof(T));
    T v;
    std::memcpy(&v, data_.data() + at_, sizeof(T));  // x86/ARM hosts are little-endian
    at_ += sizeof(T);
    return v;
  }
  std::string ReadName() {
    const std::size_t end = data_.find('\0', at_);
    if (end == std::string::npos) Fail("an image name has no terminating NUL");
    std::string name = data_.substr(at_, end - at_);
    at_ = end + 1;
    return name;
  }
  // A count that cannot exceed what is left in the file (each item >= item_bytes).
  std::uint64_t ReadCount(std::size_t item_bytes) {
    const auto n = Read<std::uint64_t>();
    if (item_bytes > 0 && n > (data_.size() - at_) / item_bytes)
      Fail("a count of " + std::to_string(n) + " is larger than the file");
    return n;
  }
  void SetRecord(const std::string& record) { record_ = record; }
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(path_ + (record_.empty() ? "" : ", " + record_) + ": " + what);
  }
  void ExpectEnd() const {
    if (at_ != data_.size())
      Fail(std::to_string(data_.size() - at_) + " bytes after the last record");
  }

 private:
  void Need(std::size_t n) const {
    if (data_.size() - at_ < n) Fail("the file ends in the middle of a record");
  }
  std::string path_, record_;
  std::string data_;
  std::size_t at_ = 0;
};

}  // namespace

ColmapModel ReadColmapBinary(const std::string& dir) {
  ColmapModel m;
  std::unordered_map<std::int64_t, int> camera_index, image_index;
  std::unordered_map<std::uint64_t, std::int64_t> point_index;

  BinaryFile cameras(dir + "/cameras.bin");
  const std::uint64_t num_cameras = cameras.ReadCount(24);
  for (std::uint64_t i = 0; i < num_cameras; ++i) {
    cameras.SetRecord("camera " + std::to_string(i + 1));
    const auto id = cameras.Read<std::uint32_t>();
    const auto model_id = cameras.Read<std::int32_t>();
    const auto width = cameras.Read<std::uint64_t>(), height = cameras.Read<std::uint64_t>();
    const int count = ColmapParameterCount(model_id);
    if (count == 0) cameras.Fail("unknown camera model id " + std::to_string(model_id));
    std::vector<double> params;
    for (int k = 0; k < count; ++k) params.push_back(cameras.Read<double>());
    if (width == 0 || height == 0 || width > 1u << 20 || height > 1u << 20)
      cameras.Fail("image size " + std::to_string(width) + "x" + std::to_string(height));
    if (!camera_index.emplace(id, static_cast<int>(m.cameras.size())).second)
      cameras.Fail("camera id " + std::to_string(id) + " appears twice");
    try {
      m.cameras.push_back(FromColmapCamera(ColmapModelName(model_id), static_cast<int>(width),
                                           static_cast<int>(height), params));
    } catch (const InputError& e) {
      cameras.Fail(e.what());
    }
    m.camera_ids.push_back(id);
  }
  cameras.SetRecord("");
  cameras.ExpectEnd();

  // Point ids first (keypoints refer to them), as in the text reader.
  BinaryFile points(dir + "/points3D.bin");
  struct RawPoint {
    ColmapPoint point;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> track;
  };
  std::vector<RawPoint> raw_points;
  const std::uint64_t num_points = points.ReadCount(43 + 8);
  for (std::uint64_t i = 0; i < num_points; ++i) {
    points.SetRecord("point " + std::to_string(i + 1));
    RawPoint r;
    const auto id = points.Read<std::uint64_t>();
    for (int k = 0; k < 3; ++k) r.point.position[k] = points.Read<double>();
    for (int k = 0; k < 3; ++k) r.point.rgb[k] = points.Read<std::uint8_t>();
    r.point.error_px = points.Read<double>();
    const std::uint64_t length = points.ReadCount(8);
    for (std::uint64_t k = 0; k < length; ++k) {
      const auto image = points.Read<std::uint32_t>();
      r.track.emplace_back(image, points.Read<std::uint32_t>());
    }
    if (!r.point.position.allFinite()) points.Fail("the position is not finite");
    if (!point_index.emplace(id, static_cast<std::int64_t>(raw_points.size())).second)
      points.Fail("point id " + std::to_string(id) + " appears twice");
    raw_points.push_back(std::move(r));
  }
  points.SetRecord("");
  points.ExpectEnd();

  BinaryFile images(dir + "/images.bin");
  const std::uint64_t num_images = images.ReadCount(4 + 56 + 4 + 1 + 8);
  for (std::uint64_t i = 0; i < num_images; ++i) {
    images.SetRecord("image " + std::to_string(i + 1));
    ColmapImage image;
    image.id = images.Read<std::uint32_t>();
    double v[7];
    for (double& x : v) x = images.Read<double>();
    const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
    if (!(q.norm() > 1e-9)) images.Fail("the rotation quaternion is zero or not finite");
    image.cam_from_world.linear() = q.normalized().toRotationMatrix();
    image.cam_from_world.translation() = Eigen::Vector3d(v[4], v[5], v[6]);
    const auto camera = camera_index.find(images.Read<std::uint32_t>());
    if (camera == camera_index.end()) images.Fail("its camera is not in cameras.bin");
    image.camera = camera->second;
    image.name = images.ReadName();
    images.SetRecord("image " + image.name);
    const std::uint64_t count = images.ReadCount(24);
    for (std::uint64_t k = 0; k < count; ++k) {
      ColmapImage::Keypoint kp;
      const double x = images.Read<double>(), y = images.Read<double>();
      kp.pixel = Eigen::Vector2d(x - 0.5, y - 0.5);
      const auto id = images.Read<std::uint64_t>();
      if (id != std::numeric_limits<std::uint64_t>::max()) {
        const auto p = point_index.find(id);
        if (p == point_index.end())
          images.Fail("point id " + std::to_string(id) + " is not in points3D.bin");
        kp.point = p->second;
      }
      image.keypoints.push_back(kp);
    }
    if (!image_index.emplace(image.id, static_cast<int>(m.images.size())).second)
      images.Fail("image id " + std::to_string(image.id) + " appears twice");
    m.images.push_back(std::move(image));
  }
  images.SetRecord("");
  images.ExpectEnd();

  for (std::size_t i = 0; i < raw_points.size(); ++i) {
    RawPoint& r = raw_points[i];
    for (const auto& [image_id, keypoint] : r.track) {
      const auto image = image_index.find(image_id);
      if (image == image_index.end())
        points.Fail("point " + std::to_string(i + 1) + ": image id " + std::to_string(image_id) +
                    " is not in images.bin");
      if (keypoint >= m.images[static_cast<std::size_t>(image->second)].keypoints.size())
        points.Fail("point " + std::to_string(i + 1) + ": image " + std::to_string(image_id) +
                    " has no keypoint " + std::to_string(keypoint));
      r.point.track.push_back({image->second, static_cast<int>(keypoint)});
    }
    m.points.push_back(std::move(r.point));
  }
  return m;
}

ColmapModel ReadColmapModel(const std::string& dir) {
  std::error_code ec;
  if (std::filesystem::exists(dir + "/cameras.bin", ec)) return ReadColmapBinary(dir);
  return ReadColmapText(dir);
}

}  // namespace flue::io
