#pragma once

// COLMAP's text model (cameras.txt, images.txt, points3D.txt), written exactly
// as https://colmap.github.io/format.html specifies: camera models PINHOLE,
// OPENCV (radtan) and OPENCV_FISHEYE (equidistant); images as cam_from_world
// (QW QX QY QZ TX TY TZ) with their POINTS2D line; points with their tracks.
// COLMAP puts the centre of the top-left pixel at (0.5, 0.5), flue (OpenCV,
// Kalibr) at (0, 0): principal points and observations are shifted by half a
// pixel on the way out.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/camera.h"

namespace flue::io {

struct ColmapImage {
  std::int64_t id = 0;  // COLMAP's image id; 0: written as index + 1
  std::string name;     // relative to the image folder COLMAP is given
  int camera = 0;       // index into ColmapModel::cameras
  Eigen::Isometry3d cam_from_world = Eigen::Isometry3d::Identity();
  struct Keypoint {
    Eigen::Vector2d pixel;    // flue convention
    std::int64_t point = -1;  // index into ColmapModel::points, -1 if none
  };
  std::vector<Keypoint> keypoints;
};

struct ColmapPoint {
  Eigen::Vector3d position;
  Eigen::Matrix<std::uint8_t, 3, 1> rgb{128, 128, 128};
  double error_px = 0;
  struct Element {
    int image = 0;     // index into ColmapModel::images
    int keypoint = 0;  // index into that image's keypoints
  };
  std::vector<Element> track;
};

struct ColmapModel {
  std::vector<Camera> cameras;
  std::vector<std::int64_t> camera_ids;  // COLMAP's camera ids; empty: index + 1
  std::vector<ColmapImage> images;
  std::vector<ColmapPoint> points;
};

// A camera as COLMAP stores it: model id and name, parameters in its pixel
// convention (principal point + 0.5).
struct ColmapCamera {
  int model_id = 1;
  std::string model = "PINHOLE";
  int width = 0, height = 0;
  std::vector<double> params;
};
// PINHOLE, OPENCV (radtan) or OPENCV_FISHEYE (equidistant).
ColmapCamera ToColmapCamera(const Camera& camera);
// SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE; throws
// flue::InputError saying what is wrong otherwise (the caller adds the place).
Camera FromColmapCamera(const std::string& model, int width, int height,
                        const std::vector<double>& params);
// COLMAP's name for a model id (0-10), empty for an unknown one; its parameter count.
std::string ColmapModelName(int model_id);
int ColmapParameterCount(int model_id);

// Writes DIR/cameras.txt, images.txt, points3D.txt with the ids given (index + 1
// where none is). Throws flue::IoError when writing fails, flue::InputError for
// dangling indices or repeated ids.
void WriteColmapText(const std::string& dir, const ColmapModel& model);

// Reads a text model written by COLMAP or by any tool that follows its format:
// ids in any order, mapped to indices; camera models SIMPLE_PINHOLE, PINHOLE,
// SIMPLE_RADIAL, RADIAL (as radtan with p1 = p2 = 0), OPENCV and OPENCV_FISHEYE.
// Throws flue::IoError for a missing file, flue::InputError naming the file and
// line for anything malformed, another camera model, or an id that is missing.
// Ids are kept in ColmapImage::id and ColmapModel::camera_ids.
ColmapModel ReadColmapText(const std::string& dir);

// The binary model COLMAP's mappers write (cameras.bin, images.bin,
// points3D.bin, little-endian, as colmap/base/reconstruction.cc writes them).
// Same contract as the text reader; errors name the file and the record.
ColmapModel ReadColmapBinary(const std::string& dir);

// Binary when DIR/cameras.bin exists (as COLMAP itself prefers), else text.
ColmapModel ReadColmapModel(const std::string& dir);

}  // namespace flue::io
