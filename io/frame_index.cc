#include "io/frame_index.h"

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::io {

std::string FrameIndex::PathOf(std::size_t i) const {
  return (std::filesystem::path(data_dir_) / frames_.at(i).file).string();
}

cv::Mat FrameIndex::Load(std::size_t i) const {
  const std::string path = PathOf(i);
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) throw IoError(path + ": cannot decode image");
  return image;
}

FrameIndexContents ReadFrameIndexTolerant(const std::string& csv_path, const std::string& data_dir,
                                          const std::string& place) {
  FrameIndexContents out;
  std::vector<FrameRecord> frames;
  const std::string content = ReadTextFile(csv_path);
  TimeOrder order;
  for (const TextLine& line : SplitLines(content)) {
    const std::string_view text = Trim(line.text);
    if (text.empty() || text.front() == '#') continue;
    const std::string at = place + ":" + std::to_string(line.number);
    const auto fields = SplitFields(text, ',');
    if (fields.size() != 2) {
      out.problems.Error(at, "expected 2 fields (timestamp [ns], filename), found " +
                                 std::to_string(fields.size()));
      continue;
    }
    const auto t_ns = ParseInt64(fields[0]);
    if (!t_ns) {
      out.problems.Error(
          at, "timestamp '" + std::string(fields[0]) + "' is not an integer number of nanoseconds");
      continue;
    }
    if (fields[1].empty()) {
      out.problems.Error(at, "filename is empty");
      continue;
    }
    // A longer name cannot exist (NAME_MAX on Linux); the file system calls
    // on it would fail with ENAMETOOLONG far from this row.
    if (fields[1].size() > kMaxFrameFileName) {
      out.problems.Error(at, "filename of " + std::to_string(fields[1].size()) +
                                 " characters; a file name has at most " +
                                 std::to_string(kMaxFrameFileName));
      continue;
    }
    if (const std::string error = order.Check(*t_ns); !error.empty()) {
      out.problems.Error(at, error);
      continue;
    }
    frames.push_back({*t_ns, std::string(fields[1]), line.number});
    order.Accept(*t_ns);
  }
  if (frames.empty() && !out.problems.HasErrors()) out.problems.Error(place, "lists no frames");
  out.index = FrameIndex(data_dir, std::move(frames));
  return out;
}

void WriteFrameCsv(const std::string& csv_path, const FrameIndex& index) {
  std::ofstream out = OpenForWriting(csv_path);
  out << "#timestamp [ns],filename\n";
  for (const FrameRecord& frame : index.frames()) out << frame.t_ns << ',' << frame.file << '\n';
  CloseChecked(out, csv_path);
}

}  // namespace flue::io
