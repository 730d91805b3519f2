#include "io/colmap_model.h"

#include <fstream>

#include <gtest/gtest.h>

#include "io/error.h"
#include "io/subprocess.h"
#include "io/text_lines.h"
#include "tests/support/flight_fixture.h"

namespace flue::io {
namespace {

using testing::TempDir;
using testing::WriteFile;

ColmapModel TwoImageModel() {
  ColmapModel m;
  m.cameras.emplace_back(640, 400, PinholeIntrinsics{390, 388, 319.5, 201.25},
                         DistortionModel::kRadTan, std::vector<double>{-0.12, 0.05, 1e-4, -2e-4});
  m.cameras.emplace_back(640, 400, PinholeIntrinsics{400, 400, 320, 200},
                         DistortionModel::kEquidistant, std::vector<double>{0.1, -0.01, 0.001, 0});
  for (int i = 0; i < 2; ++i) {
    ColmapImage image;
    image.name = "mav0/cam" + std::to_string(i) + "/data/17.png";
    image.camera = i;
    image.cam_from_world = Eigen::Translation3d(0.1 * i, -0.2, 1.5) *
                           Eigen::AngleAxisd(0.3 + i, Eigen::Vector3d(1, 2, 3).normalized());
    image.keypoints = {{{10.25, 20.5}, 0}, {{100, 200}, -1}, {{300.75, 12}, 1}};
    m.images.push_back(image);
  }
  m.points = {{{1, 2, 3}, {10, 20, 30}, 0.25, {{0, 0}, {1, 0}}},
              {{-1, 0.5, 2}, {255, 0, 7}, 0.5, {{0, 2}, {1, 2}}}};
  return m;
}

TEST(ColmapModel, TextRoundTripKeepsEverything) {
  TempDir dir;
  const ColmapModel in = TwoImageModel();
  WriteColmapText(dir.path().string(), in);
  const ColmapModel out = ReadColmapText(dir.path().string());
  ASSERT_EQ(out.cameras.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(out.cameras[c].model(), in.cameras[c].model());
    EXPECT_EQ(out.cameras[c].width(), 640);
    EXPECT_NEAR(out.cameras[c].intrinsics().cx, in.cameras[c].intrinsics().cx, 1e-12);
    EXPECT_NEAR(out.cameras[c].intrinsics().cy, in.cameras[c].intrinsics().cy, 1e-12);
    EXPECT_EQ(out.cameras[c].coeffs(), in.cameras[c].coeffs());
  }
  ASSERT_EQ(out.images.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(out.images[i].name, in.images[i].name);
    EXPECT_EQ(out.images[i].camera, in.images[i].camera);
    EXPECT_TRUE(out.images[i].cam_from_world.isApprox(in.images[i].cam_from_world, 1e-12));
    ASSERT_EQ(out.images[i].keypoints.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR((out.images[i].keypoints[k].pixel - in.images[i].keypoints[k].pixel).norm(), 0,
                  1e-12);
      EXPECT_EQ(out.images[i].keypoints[k].point, in.images[i].keypoints[k].point);
    }
  }
  ASSERT_EQ(out.points.size(), 2u);
  EXPECT_EQ(out.points[1].rgb, in.points[1].rgb);
  EXPECT_EQ(out.points[1].position, in.points[1].position);
  ASSERT_EQ(out.points[1].track.size(), 2u);
  EXPECT_EQ(out.points[1].track[1].image, 1);
  EXPECT_EQ(out.points[1].track[1].keypoint, 2);
}

// COLMAP itself converts the text model to its binary one, which is read
// back: ids (not from 1, not in order) and every value survive.
TEST(ColmapModel, ReadsTheBinaryModelCOLMAPWrites) {
  ASSERT_FALSE(FindProgram("colmap").empty()) << "colmap is not installed (scripts/setup.sh)";
  TempDir dir;
  ColmapModel in = TwoImageModel();
  in.camera_ids = {5, 2};
  in.images[0].id = 7;
  in.images[1].id = 3;
  WriteColmapText(dir / "text", in);
  std::filesystem::create_directories(dir / "bin");
  ProcessOptions p;
  p.argv = {"colmap",        "model_converter", "--input_path",  dir / "text",
            "--output_path", dir / "bin",       "--output_type", "BIN"};
  ASSERT_TRUE(RunProcess(p).ok());
  const ColmapModel out = ReadColmapModel(dir / "bin");  // prefers the .bin files
  ASSERT_EQ(out.cameras.size(), 2u);
  ASSERT_EQ(out.images.size(), 2u);
  ASSERT_EQ(out.points.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const ColmapImage& a = out.images[i];
    const ColmapImage& b = a.id == 7 ? in.images[0] : in.images[1];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(out.camera_ids[static_cast<std::size_t>(a.camera)],
              in.camera_ids[static_cast<std::size_t>(b.camera)]);
    const Camera& ca = out.cameras[static_cast<std::size_t>(a.camera)];
    const Camera& cb = in.cameras[static_cast<std::size_t>(b.camera)];
    EXPECT_EQ(ca.model(), cb.model());
    EXPECT_NEAR(ca.intrinsics().cx, cb.intrinsics().cx, 1e-9);
    EXPECT_EQ(ca.coeffs(), cb.coeffs());
    EXPECT_TRUE(a.cam_from_world.isApprox(b.cam_from_world, 1e-12));
    ASSERT_EQ(a.keypoints.size(), 3u);
    EXPECT_NEAR((a.keypoints[2].pixel - b.keypoints[2].pixel).norm(), 0, 1e-9);
    EXPECT_EQ(a.keypoints[1].point, -1);
  }
  for (const ColmapPoint& point : out.points) {
    const ColmapPoint& truth = point.position.x() > 0 ? in.points[0] : in.points[1];
    EXPECT_EQ(point.position, truth.position);
    EXPECT_EQ(point.rgb, truth.rgb);
    ASSERT_EQ(point.track.size(), 2u);
    for (const ColmapPoint::Element& e : point.track) {
      const ColmapImage& image = out.images[static_cast<std::size_t>(e.image)];
      EXPECT_EQ(&out.points[static_cast<std::size_t>(
                    image.keypoints[static_cast<std::size_t>(e.keypoint)].point)],
                &point);
    }
  }
  // A truncated file names itself and the record.
  const std::string images = ReadTextFile(dir / "bin/images.bin");
  std::ofstream(dir / "bin/images.bin", std::ios::binary) << images.substr(0, images.size() - 5);
  try {
    ReadColmapBinary(dir / "bin");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("images.bin, image"), std::string::npos) << e.what();
  }
}

// As COLMAP writes it: ids not in order and not from 1, an image without
// keypoints (an empty POINTS2D line), SIMPLE_RADIAL, comments.
void WriteColmapStyleModel(const TempDir& dir, const std::string& camera_line) {
  WriteFile(dir / "cameras.txt", "# Camera list\n" + camera_line + "\n");
  WriteFile(dir / "images.txt",
            "# Image list with two lines of data per image:\n"
            "9 1 0 0 0 0 0 0 7 b.png\n"
            "\n"
            "4 1 0 0 0 1 2 3 7 a.png\n"
            "50.5 60.5 1234 1 1 -1\n");
  WriteFile(dir / "points3D.txt", "# 3D point list\n1234 0 0 5 1 2 3 0.7 4 0\n");
}

TEST(ColmapModel, ReadsIdsAsCOLMAPWritesThem) {
  TempDir dir;
  WriteColmapStyleModel(dir, "7 SIMPLE_RADIAL 100 80 90 50.5 40.5 -0.1");
  const ColmapModel m = ReadColmapText(dir.path().string());
  ASSERT_EQ(m.cameras.size(), 1u);
  EXPECT_EQ(m.cameras[0].model(), DistortionModel::kRadTan);
  EXPECT_EQ(m.cameras[0].coeffs(), (std::vector<double>{-0.1, 0, 0, 0}));
  EXPECT_DOUBLE_EQ(m.cameras[0].intrinsics().fy, 90);
  EXPECT_DOUBLE_EQ(m.cameras[0].intrinsics().cx, 50);
  ASSERT_EQ(m.images.size(), 2u);
  EXPECT_EQ(m.images[0].name, "b.png");
  EXPECT_TRUE(m.images[0].keypoints.empty());
  ASSERT_EQ(m.images[1].keypoints.size(), 2u);
  EXPECT_EQ(m.images[1].keypoints[0].pixel, Eigen::Vector2d(50, 60));
  EXPECT_EQ(m.images[1].keypoints[0].point, 0);
  EXPECT_EQ(m.images[1].keypoints[1].point, -1);
  ASSERT_EQ(m.points.size(), 1u);
  ASSERT_EQ(m.points[0].track.size(), 1u);
  EXPECT_EQ(m.points[0].track[0].image, 1);  // image id 4 is the second image
}

TEST(ColmapModel, MalformedModelsNameFileAndLine) {
  TempDir dir;
  WriteColmapStyleModel(dir, "7 FULL_OPENCV 100 80 1 2 3 4 5 6 7 8 9 10 11 12");
  try {
    ReadColmapText(dir.path().string());
    FAIL() << "an unsupported camera model was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cameras.txt:2: camera model FULL_OPENCV"),
              std::string::npos)
        << e.what();
  }
  WriteColmapStyleModel(dir, "7 PINHOLE 100 80 90 90 50");
  EXPECT_THROW(ReadColmapText(dir.path().string()), InputError);
  WriteColmapStyleModel(dir, "7 PINHOLE 100 80 90 90 50 40");
  WriteFile(dir / "points3D.txt", "1234 0 0 5 1 2 3 0.7 4 5\n");  // keypoint 5 does not exist
  try {
    ReadColmapText(dir.path().string());
    FAIL() << "a track to a missing keypoint was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("points3D.txt:1: image 4 has no keypoint 5"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove(dir / "images.txt");
  EXPECT_THROW(ReadColmapText(dir.path().string()), IoError);
}

}  // namespace
}  // namespace flue::io
