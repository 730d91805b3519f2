#include "io/pose_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::io {

namespace {

// Quaternions off unit length by more than this are not rounding; reject them.
constexpr double kQuaternionNormTolerance = 1e-2;
// Larger coordinates are no pose in metres (1e300 m passed once).
constexpr double kMaxPositionM = 1e8;

struct RowParser {
  const std::string& place;
  Problems& problems;
  std::vector<StampedPose>& poses;

  TimeOrder order;

  std::string At(const TextLine& line) const { return place + ":" + std::to_string(line.number); }

  // Validates one parsed row and appends it; values are t, p(3), q(w, x, y, z).
  void Add(const TextLine& line, std::int64_t t_ns, const double* p, const double* q) {
    if (const std::string error = order.Check(t_ns); !error.empty()) {
      return problems.Error(At(line), error);
    }
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(p[i])) return problems.Error(At(line), "position is not finite");
      if (std::abs(p[i]) > kMaxPositionM)
        return problems.Error(At(line), "position " + FormatDouble(p[i]) + " m is beyond +-" +
                                            FormatDouble(kMaxPositionM) +
                                            " m (positions are metres; UTM northings fit)");
    }
    for (int i = 0; i < 4; ++i) {
      if (!std::isfinite(q[i])) return problems.Error(At(line), "quaternion is not finite");
    }
    Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    const double norm = quat.norm();
    if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
      return problems.Error(At(line), "quaternion norm " + FormatDouble(norm) +
                                          " is not 1 (is the column order w, x, y, z?)");
    }
    StampedPose pose;
    pose.t_ns = t_ns;
    pose.world_from_body.linear() = quat.normalized().toRotationMatrix();
    pose.world_from_body.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
    poses.push_back(pose);
    order.Accept(t_ns);
  }
};

bool ParseNumbers(const std::vector<std::string_view>& fields, std::size_t first, double* out,
                  std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    const auto v = ParseDouble(fields[first + i]);
    if (!v) return false;
    out[i] = *v;
  }
  return true;
}

}  // namespace

PoseFormat GuessPoseFormat(const std::string& path, const std::string& content) {
  if (std::filesystem::path(path).extension() == ".csv") return PoseFormat::kEurocCsv;
  // By the first data row: a comment may hold commas in either format (TUM's
  // "# timestamp tx ... qw  (world_from_body, onboard estimate)"). Only a file
  // of comments alone goes by its first comment (EuRoC's header has commas).
  std::string_view first;
  for (const TextLine& line : SplitLines(content)) {
    const std::string_view text = Trim(line.text);
    if (text.empty()) continue;
    if (first.empty()) first = text;
    if (text.front() == '#') continue;
    first = text;
    break;
  }
  return first.find(',') != std::string_view::npos ? PoseFormat::kEurocCsv : PoseFormat::kTum;
}

PoseFileContents ReadPoseFileTolerant(const std::string& path, const std::string& place) {
  PoseFileContents out;
  const std::string content = ReadTextFile(path);
  out.format = GuessPoseFormat(path, content);
  std::vector<StampedPose> poses;
  RowParser parser{place, out.problems, poses, {}};
  const bool csv = out.format == PoseFormat::kEurocCsv;
  for (const TextLine& line : SplitLines(content)) {
    const std::string_view text = Trim(line.text);
    if (text.empty() || text.front() == '#') continue;
    const auto fields = SplitFields(text, csv ? ',' : ' ');
    if (fields.size() < 8) {
      out.problems.Error(parser.At(line),
                         "expected 8 fields (" +
                             std::string(csv ? "timestamp [ns], p x y z, q w x y z"
                                             : "timestamp [s] tx ty tz qx qy qz qw") +
                             "), found " + std::to_string(fields.size()));
      continue;
    }
    const auto t_ns = csv ? ParseInt64(fields[0]) : ParseSecondsToNs(fields[0]);
    double p[3], q_file[4];
    if (!t_ns) {
      out.problems.Error(parser.At(line),
                         "timestamp '" + std::string(fields[0]) + "' is not " +
                             (csv ? "an integer number of nanoseconds" : "a number of seconds"));
      continue;
    }
    if (!ParseNumbers(fields, 1, p, 3) || !ParseNumbers(fields, 4, q_file, 4)) {
      out.problems.Error(parser.At(line), "a pose field is not a number");
      continue;
    }
    // EuRoC stores w first, TUM stores w last.
    const double q[4] = {csv ? q_file[0] : q_file[3], csv ? q_file[1] : q_file[0],
                         csv ? q_file[2] : q_file[1], csv ? q_file[3] : q_file[2]};
    parser.Add(line, *t_ns, p, q);
  }
  if (poses.empty() && !out.problems.HasErrors()) out.problems.Error(place, "holds no poses");
  out.trajectory = Trajectory(std::move(poses));
  return out;
}

Trajectory ReadPoseFile(const std::string& path) {
  PoseFileContents contents = ReadPoseFileTolerant(path, path);
  contents.problems.ThrowIfErrors(path);
  return std::move(contents.trajectory);
}

void WriteEurocPoses(const std::string& path, const Trajectory& trajectory) {
  std::ofstream out = OpenForWriting(path);
  out << "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],"
         "q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n";
  for (const StampedPose& pose : trajectory.poses()) {
    const Eigen::Vector3d& p = pose.world_from_body.translation();
    const Eigen::Quaterniond q(pose.world_from_body.linear());
    out << pose.t_ns << ',' << FormatDouble(p.x()) << ',' << FormatDouble(p.y()) << ','
        << FormatDouble(p.z()) << ',' << FormatDouble(q.w()) << ',' << FormatDouble(q.x()) << ','
        << FormatDouble(q.y()) << ',' << FormatDouble(q.z()) << '\n';
  }
  CloseChecked(out, path);
}

void WriteTumPoses(const std::string& path, const Trajectory& trajectory) {
  std::ofstream out = OpenForWriting(path);
  out << "# timestamp tx ty tz qx qy qz qw\n";
  for (const StampedPose& pose : trajectory.poses()) {
    const Eigen::Vector3d& p = pose.world_from_body.translation();
    const Eigen::Quaterniond q(pose.world_from_body.linear());
    out << FormatNsAsSeconds(pose.t_ns) << ' ' << FormatDouble(p.x()) << ' ' << FormatDouble(p.y())
        << ' ' << FormatDouble(p.z()) << ' ' << FormatDouble(q.x()) << ' ' << FormatDouble(q.y())
        << ' ' << FormatDouble(q.z()) << ' ' << FormatDouble(q.w()) << '\n';
  }
  CloseChecked(out, path);
}

}  // namespace flue::io
