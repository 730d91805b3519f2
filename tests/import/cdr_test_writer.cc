// The CDR half of mcap_test_writer.h: XCDR1 from the rules (DDS-XTypes 7.4.1),
// fields in the order of the ROS 2 .msg definitions.

#include <cstring>

#include "tests/import/mcap_test_writer.h"

namespace flue::import::testing {

CdrWriter::CdrWriter(bool little_endian) : little_(little_endian) {
  bytes_ = {0x00, static_cast<std::uint8_t>(little_endian ? 0x01 : 0x00), 0x00, 0x00};
}

void CdrWriter::Align(std::size_t n) {
  while ((bytes_.size() - 4) % n != 0) bytes_.push_back(0);
}

void CdrWriter::Raw(const void* p, std::size_t n) {
  const auto* b = static_cast<const std::uint8_t*>(p);
  // The host is little-endian (as flue's targets); big endian reverses.
  if (little_) {
    bytes_.insert(bytes_.end(), b, b + n);
  } else {
    for (std::size_t i = n; i-- > 0;) bytes_.push_back(b[i]);
  }
}

void CdrWriter::U8(std::uint8_t v) { bytes_.push_back(v); }

void CdrWriter::U32(std::uint32_t v) {
  Align(4);
  Raw(&v, 4);
}

void CdrWriter::F64(double v) {
  Align(8);
  Raw(&v, 8);
}

void CdrWriter::String(const std::string& s) {
  U32(static_cast<std::uint32_t>(s.size() + 1));
  bytes_.insert(bytes_.end(), s.begin(), s.end());
  bytes_.push_back(0);
}

void CdrWriter::ByteSequence(const std::uint8_t* data, std::size_t n) {
  U32(static_cast<std::uint32_t>(n));
  bytes_.insert(bytes_.end(), data, data + n);
}

void CdrWriter::Header(std::int64_t stamp_ns, const std::string& frame_id) {
  I32(static_cast<std::int32_t>(stamp_ns / 1'000'000'000));
  U32(static_cast<std::uint32_t>(stamp_ns % 1'000'000'000));
  String(frame_id);
}

Bytes ImageMessage(std::int64_t stamp_ns, const cv::Mat& pixels, const std::string& encoding,
                   bool little_endian, std::uint32_t step) {
  CdrWriter w(little_endian);
  w.Header(stamp_ns, "camera");
  w.U32(static_cast<std::uint32_t>(pixels.rows));
  w.U32(static_cast<std::uint32_t>(pixels.cols));
  w.String(encoding);
  const std::size_t row = pixels.cols * pixels.elemSize();
  if (step == 0) step = static_cast<std::uint32_t>(row);
  const bool big16 = !little_endian && pixels.elemSize1() == 2;
  w.U8(big16 ? 1 : 0);
  w.U32(step);
  Bytes data(std::size_t{step} * pixels.rows, 0);
  for (int r = 0; r < pixels.rows; ++r) {
    std::memcpy(data.data() + std::size_t{step} * r, pixels.ptr(r),
                std::min<std::size_t>(row, step));
    if (big16)
      for (std::size_t i = 0; i + 1 < row; i += 2)
        std::swap(data[step * r + i], data[step * r + i + 1]);
  }
  w.ByteSequence(data.data(), data.size());
  return w.Finish();
}

Bytes CompressedImageMessage(std::int64_t stamp_ns, const std::string& format, const Bytes& data) {
  CdrWriter w;
  w.Header(stamp_ns, "camera");
  w.String(format);
  w.ByteSequence(data.data(), data.size());
  return w.Finish();
}

Bytes ImuMessage(std::int64_t stamp_ns, const double gyro[3], const double accel[3],
                 bool little_endian) {
  CdrWriter w(little_endian);
  w.Header(stamp_ns, "imu");
  for (double q : {0.0, 0.0, 0.0, 1.0}) w.F64(q);
  for (int i = 0; i < 9; ++i) w.F64(-1);
  for (int i = 0; i < 3; ++i) w.F64(gyro[i]);
  for (int i = 0; i < 9; ++i) w.F64(0.01);
  for (int i = 0; i < 3; ++i) w.F64(accel[i]);
  for (int i = 0; i < 9; ++i) w.F64(0.02);
  return w.Finish();
}

Bytes PoseMessage(const std::string& schema_name, std::int64_t stamp_ns, const double xyz[3],
                  const double qxyzw[4], bool little_endian) {
  CdrWriter w(little_endian);
  w.Header(stamp_ns, "world");
  const bool odometry = schema_name == "nav_msgs/msg/Odometry";
  if (odometry) w.String("body");
  for (int i = 0; i < 3; ++i) w.F64(xyz[i]);
  for (int i = 0; i < 4; ++i) w.F64(qxyzw[i]);
  if (schema_name != "geometry_msgs/msg/PoseStamped")
    for (int i = 0; i < 36; ++i) w.F64(0.001);
  if (odometry)  // twist: linear, angular, covariance
    for (int i = 0; i < 6 + 36; ++i) w.F64(0.0);
  return w.Finish();
}

}  // namespace flue::import::testing
