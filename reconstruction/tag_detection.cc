#include "reconstruction/tag_detection.h"

#include <algorithm>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <opencv2/imgproc.hpp>

#include "io/error.h"

namespace flue::recon {

struct TagDetector::Impl {
  TagDetectorOptions options;
  apriltag_family_t* family = nullptr;
  apriltag_detector_t* detector = nullptr;
};

std::string TagDetectorOptions::Check() const {
  if (!(quad_decimate >= 1 && quad_decimate <= 8)) return "quad decimation must be in [1, 8]";
  if (threads < 1 || threads > 64) return "detector threads must be in [1, 64]";
  if (max_hamming < 0 || max_hamming > 2) return "max hamming must be in [0, 2]";
  if (min_decision_margin < 0) return "decision margin must not be negative";
  if (border_px < 0) return "border must not be negative";
  return {};
}

TagDetector::TagDetector(const TagDetectorOptions& options) : impl_(std::make_unique<Impl>()) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  impl_->options = options;
  impl_->family = tag36h11_create();
  impl_->detector = apriltag_detector_create();
  apriltag_detector_add_family_bits(impl_->detector, impl_->family, options.max_hamming);
  impl_->detector->quad_decimate = options.quad_decimate;
  impl_->detector->nthreads = options.threads;
  impl_->detector->refine_edges = true;
}

TagDetector::~TagDetector() {
  apriltag_detector_destroy(impl_->detector);
  tag36h11_destroy(impl_->family);
}

std::vector<TagDetection> TagDetector::Detect(const cv::Mat& image) const {
  if (image.empty() || image.depth() != CV_8U)
    throw InputError("tag detection needs an 8-bit image");
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  if (!grey.isContinuous()) grey = grey.clone();
  image_u8_t im{grey.cols, grey.rows, static_cast<int32_t>(grey.step[0]), grey.data};
  zarray_t* found = apriltag_detector_detect(impl_->detector, &im);
  std::vector<TagDetection> out;
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* d = nullptr;
    zarray_get(found, i, &d);
    if (d->hamming > impl_->options.max_hamming ||
        d->decision_margin < impl_->options.min_decision_margin) {
      continue;
    }
    const double b = impl_->options.border_px;
    bool inside = true;
    for (int k = 0; k < 4; ++k) {
      inside = inside && d->p[k][0] - 0.5 >= b && d->p[k][1] - 0.5 >= b &&
               d->p[k][0] - 0.5 <= grey.cols - 1 - b && d->p[k][1] - 0.5 <= grey.rows - 1 - b;
    }
    if (!inside) continue;
    TagDetection& t = out.emplace_back();
    t.id = d->id;
    t.hamming = d->hamming;
    t.decision_margin = d->decision_margin;
    // apriltag puts pixel centres at half-integers (pixel (0, 0) spans [0, 1)); flue at
    // integers.
    for (int k = 0; k < 4; ++k) t.corners[k] = Eigen::Vector2d(d->p[k][0] - 0.5, d->p[k][1] - 0.5);
  }
  apriltag_detections_destroy(found);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

}  // namespace flue::recon
