#pragma once

// The frames of one camera stream of an EuRoC/ASL recording:
//   mav0/camN/data.csv   "#timestamp [ns],filename"
//   mav0/camN/data/      the images, named in data.csv
// Images are decoded only when asked for, one at a time.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "io/problem.h"

namespace flue::io {

// The longest frame file name data.csv may give (NAME_MAX on Linux).
inline constexpr std::size_t kMaxFrameFileName = 255;

struct FrameRecord {
  std::int64_t t_ns = 0;  // camera clock
  std::string file;       // relative to the data folder
  int csv_line = 0;       // line in data.csv, for messages; 0 when not from a file
};

class FrameIndex {
 public:
  FrameIndex() = default;
  FrameIndex(std::string data_dir, std::vector<FrameRecord> frames)
      : data_dir_(std::move(data_dir)), frames_(std::move(frames)) {}

  const std::string& data_dir() const { return data_dir_; }
  const std::vector<FrameRecord>& frames() const { return frames_; }
  std::size_t size() const { return frames_.size(); }
  std::string PathOf(std::size_t i) const;

  // Decodes frame i (colour, 8 bit BGR as OpenCV gives it; grey images are
  // expanded). Throws flue::IoError naming the file when it cannot be decoded.
  cv::Mat Load(std::size_t i) const;

 private:
  std::string data_dir_;
  std::vector<FrameRecord> frames_;
};

struct FrameIndexContents {
  FrameIndex index;  // the rows that parsed; timestamps strictly increasing
  Problems problems;
};

// Reads data.csv; `place` names it in problems ("mav0/cam0/data.csv"). Rows with
// a bad field count, a bad timestamp or a timestamp not after the previous row
// are reported and skipped. Does not touch the images.
FrameIndexContents ReadFrameIndexTolerant(const std::string& csv_path, const std::string& data_dir,
                                          const std::string& place);

// Writes data.csv for `index` (flue::IoError on failure).
void WriteFrameCsv(const std::string& csv_path, const FrameIndex& index);

}  // namespace flue::io
