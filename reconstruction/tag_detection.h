#pragma once

// tag36h11 detection with Debian's libapriltag (apriltag_detector_detect on the grey
// image). Corners are in flue's pixel convention (io/camera.h: (0, 0) is the centre
// of the top-left pixel) and in apriltag's order (io/tag_corners.h).

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace flue::recon {

struct TagDetection {
  int id = 0;
  std::array<Eigen::Vector2d, 4> corners;  // pixels, apriltag_detection_t::p order
  int hamming = 0;                         // bits corrected
  double decision_margin = 0;
};

struct TagDetectorOptions {
  float quad_decimate = 1.0f;       // 1: full resolution (the most accurate corners)
  int threads = 2;                  // apriltag's own worker threads
  int max_hamming = 1;              // bits a detection may have had corrected, [0, 2]
  double min_decision_margin = 20;  // weaker detections are dropped (false positives)
  // A tag with a corner this close to the image border is dropped: its edges run out
  // of the image, and the corner with them.
  double border_px = 4;
  std::string Check() const;
};

class TagDetector {
 public:
  // flue::InputError for bad options.
  explicit TagDetector(const TagDetectorOptions& options = {});
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;

  // Detections in an 8-bit image (grey, or BGR converted to grey), sorted by id.
  std::vector<TagDetection> Detect(const cv::Mat& image) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flue::recon
