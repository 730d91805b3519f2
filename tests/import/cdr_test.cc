#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "import/cdr_reader.h"
#include "import/png_encoder.h"
#include "import/ros_image.h"
#include "import/ros_messages.h"
#include "io/error.h"
#include "tests/import/mcap_test_writer.h"

namespace flue::import {
namespace {

using testing::Bytes;
using testing::CdrWriter;

TEST(Cdr, AlignsRelativeToTheEncapsulationHeaderInBothByteOrders) {
  for (bool little : {true, false}) {
    CdrWriter w(little);
    w.U8(7);
    w.F64(-2.5);  // 7 padding bytes after the uint8
    w.String("frame");
    w.U32(0xA1B2C3D4u);
    const Bytes bytes = w.Finish();
    ASSERT_EQ(bytes.size(), 4u + 8 + 8 + 4 + 6 + 2 + 4);
    CdrReader r(bytes);
    EXPECT_EQ(r.little_endian(), little);
    EXPECT_EQ(r.U8(), 7);
    EXPECT_EQ(r.F64(), -2.5);
    EXPECT_EQ(r.String(), "frame");
    EXPECT_EQ(r.U32(), 0xA1B2C3D4u);
    EXPECT_EQ(r.offset(), bytes.size() - 4);
  }
}

TEST(Cdr, RejectsOtherEncapsulationsAndShortPayloads) {
  EXPECT_THROW(CdrReader(Bytes{0x00, 0x07, 0, 0}), InputError);  // XCDR2 little endian
  EXPECT_THROW(CdrReader(Bytes{0x00}), InputError);
  CdrWriter w;
  w.U32(5);
  const Bytes bytes = w.Finish();
  CdrReader r(bytes);
  try {
    r.F64();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("float64"), std::string::npos) << e.what();
  }
}

TEST(Cdr, DecodesImuAndEachPoseTypeInBothByteOrders) {
  const double gyro[3] = {0.1, -0.2, 0.3}, accel[3] = {0.5, 9.81, -1};
  const double xyz[3] = {1, 2, 3}, q[4] = {0, 0, std::sqrt(0.5), std::sqrt(0.5)};
  for (bool little : {true, false}) {
    const Bytes imu = testing::ImuMessage(12'000'000'123, gyro, accel, little);
    CdrReader r(imu);
    const RosImu m = DecodeImu(r);
    EXPECT_EQ(m.header.StampNs(), 12'000'000'123);
    EXPECT_EQ(m.header.frame_id, "imu");
    EXPECT_EQ(m.angular_velocity[1], -0.2);
    EXPECT_EQ(m.linear_acceleration[1], 9.81);
    EXPECT_EQ(r.offset(), imu.size() - 4);
    for (const char* type :
         {"geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PoseWithCovarianceStamped",
          "nav_msgs/msg/Odometry"}) {
      const Bytes bytes = testing::PoseMessage(type, 5'500'000'000, xyz, q, little);
      CdrReader p(bytes);
      const io::StampedPose pose = ToStampedPose(DecodePose(RosTypeOf(type), p));
      EXPECT_EQ(pose.t_ns, 5'500'000'000) << type;
      EXPECT_EQ(pose.world_from_body.translation().z(), 3) << type;
      // 90 degrees about z: x goes to y.
      EXPECT_NEAR((pose.world_from_body.linear() * Eigen::Vector3d::UnitX()).y(), 1, 1e-12) << type;
    }
  }
  EXPECT_EQ(RosTypeOf("sensor_msgs/Image"), RosType::kImage);
  EXPECT_EQ(RosTypeOf("sensor_msgs/msg/PointCloud2"), RosType::kUnknown);
}

RosImage DecodedImage(const Bytes& bytes) {
  CdrReader r(bytes);
  return DecodeImage(r);
}

cv::Mat Noise(int type) {
  cv::Mat m(13, 17, type);
  cv::randu(m, 0, CV_MAT_DEPTH(type) == CV_16U ? 65535 : 255);
  return m;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(CdrImage, RawEncodingsArePixelExactInEitherByteOrderAndWithPaddedRows) {
  const cv::Mat mono8 = Noise(CV_8UC1), mono16 = Noise(CV_16UC1), colour = Noise(CV_8UC3);
  for (bool little : {true, false}) {
    EXPECT_TRUE(
        Same(ImageToMat(DecodedImage(testing::ImageMessage(1, mono8, "mono8", little))), mono8));
    EXPECT_TRUE(
        Same(ImageToMat(DecodedImage(testing::ImageMessage(1, mono16, "mono16", little))), mono16));
  }
  EXPECT_TRUE(
      Same(ImageToMat(DecodedImage(testing::ImageMessage(1, colour, "bgr8", true, 64))), colour));
  cv::Mat rgb;
  cv::cvtColor(colour, rgb, cv::COLOR_BGR2RGB);
  EXPECT_TRUE(Same(ImageToMat(DecodedImage(testing::ImageMessage(1, rgb, "rgb8"))), colour));
}

TEST(CdrImage, EachBayerPatternDebayersToTheSceneColour) {
  const cv::Vec3b bgr(40, 120, 220);  // a flat colour: every pattern must give it back
  const std::map<std::string, std::string> patterns = {{"bayer_rggb8", "RGGB"},
                                                       {"bayer_bggr8", "BGGR"},
                                                       {"bayer_gbrg8", "GBRG"},
                                                       {"bayer_grbg8", "GRBG"}};
  for (const auto& [encoding, layout] : patterns) {
    cv::Mat mosaic(16, 16, CV_8UC1);
    for (int r = 0; r < 16; ++r)
      for (int c = 0; c < 16; ++c) {
        const char ch = layout[(r % 2) * 2 + c % 2];
        mosaic.at<std::uint8_t>(r, c) = bgr[ch == 'B' ? 0 : ch == 'G' ? 1 : 2];
      }
    const cv::Mat out = ImageToMat(DecodedImage(testing::ImageMessage(1, mosaic, encoding)));
    ASSERT_EQ(out.type(), CV_8UC3);
    EXPECT_EQ(out.at<cv::Vec3b>(8, 8), bgr) << encoding;
  }
}

TEST(CdrImage, StepOrEncodingThatDisagreeWithTheSizeAreNamed) {
  const cv::Mat colour = Noise(CV_8UC3);
  RosImage image = DecodedImage(testing::ImageMessage(1, colour, "bgr8"));
  image.encoding = "mono16";  // 17 px of 2 bytes fit the 51-byte step, but not the data size
  image.step = 40;
  try {
    ImageToMat(image);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not 13 rows of step 40"), std::string::npos)
        << e.what();
  }
  image = DecodedImage(testing::ImageMessage(1, colour, "bgr8", true, 20));  // step < row
  EXPECT_THROW(ImageToMat(image), InputError);
  image.encoding = "yuv422";
  EXPECT_THROW(ImageToMat(image), InputError);
}

TEST(CdrImage, CompressedPngIsKeptAsIsAndJpegBecomesPng) {
  const cv::Mat colour = Noise(CV_8UC3);
  std::vector<std::uint8_t> png, jpeg;
  cv::imencode(".png", colour, png);
  cv::imencode(".jpg", colour, jpeg);
  RosCompressedImage m;
  m.format = "png";
  m.data = {png.data(), png.size()};
  EXPECT_EQ(CompressedToPng(m, 1), png);
  m.format = "jpeg";
  m.data = {jpeg.data(), jpeg.size()};
  const cv::Mat back = cv::imdecode(CompressedToPng(m, 1), cv::IMREAD_UNCHANGED);
  EXPECT_TRUE(Same(back, cv::imdecode(jpeg, cv::IMREAD_UNCHANGED)));
  m.format = "tiff";
  EXPECT_THROW(CompressedToPng(m, 1), InputError);
}

TEST(CdrImage, PngEncoderIsLosslessForGreyColourAndSixteenBits) {
  for (int type : {CV_8UC1, CV_8UC3, CV_16UC1}) {
    const cv::Mat pixels = Noise(type);
    for (int level : {0, 1, 9}) {
      const cv::Mat back = cv::imdecode(EncodePng(pixels, level), cv::IMREAD_UNCHANGED);
      EXPECT_TRUE(Same(back, pixels)) << "type " << type << " level " << level;
    }
  }
  EXPECT_THROW(EncodePng(cv::Mat(2, 2, CV_32FC1), 1), IoError);
}

}  // namespace
}  // namespace flue::import
