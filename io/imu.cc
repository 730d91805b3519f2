#include "io/imu.h"

#include <cmath>
#include <fstream>

#include <yaml-cpp/yaml.h>

#include "io/error.h"
#include "io/rigid.h"
#include "io/text_lines.h"
#include "io/yaml_fields.h"

namespace flue::io {

namespace {

constexpr const char* kCsvHeader =
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
    "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]";

constexpr std::size_t kListedRows = 20;

constexpr const char* kColumns[6] = {"w_RS_S_x", "w_RS_S_y", "w_RS_S_z",
                                     "a_RS_S_x", "a_RS_S_y", "a_RS_S_z"};

// Parses one data row; an empty string when it is good, else why it is not.
std::string ParseRow(const std::vector<std::string_view>& fields, ImuSample& sample) {
  if (fields.size() != 7) {
    return "expected 7 fields (timestamp [ns], w_RS_S x y z [rad/s], a_RS_S x y z [m/s^2]), "
           "found " +
           std::to_string(fields.size());
  }
  const auto t_ns = ParseInt64(fields[0]);
  if (!t_ns) {
    return "timestamp '" + std::string(fields[0]) + "' is not an integer number of nanoseconds";
  }
  sample.t_ns = *t_ns;
  double v[6];
  for (int i = 0; i < 6; ++i) {
    const auto value = ParseDouble(fields[1 + i]);
    if (!value)
      return std::string(kColumns[i]) + " '" + std::string(fields[1 + i]) + "' is not a number";
    if (!std::isfinite(*value))
      return std::string(kColumns[i]) + " is " + std::string(fields[1 + i]);
    v[i] = *value;
  }
  sample.gyro_rad_s = {v[0], v[1], v[2]};
  sample.accel_m_s2 = {v[3], v[4], v[5]};
  return {};
}

}  // namespace

ImuCsvContents ReadImuCsvTolerant(const std::string& path, const std::string& place) {
  ImuCsvContents out;
  const std::string content = ReadTextFile(path);
  TimeOrder order;
  for (const TextLine& line : SplitLines(content)) {
    const std::string_view text = Trim(line.text);
    if (text.empty() || text.front() == '#') continue;
    ImuSample sample;
    sample.line = line.number;
    const auto fields = SplitFields(text, ',');
    // A row whose values are bad still says where the clock was: check its order too.
    const auto t_ns = fields.size() == 7 ? ParseInt64(fields[0]) : std::nullopt;
    std::string error = t_ns ? order.Check(*t_ns) : std::string();
    if (error.empty()) error = ParseRow(fields, sample);
    if (!error.empty()) {
      // A wholly broken file stays readable: the first rows are listed, the rest counted.
      if (++out.rejected_rows <= kListedRows) {
        out.problems.Error(place + ":" + std::to_string(line.number), error);
      }
      continue;
    }
    order.Accept(sample.t_ns);
    out.samples.push_back(sample);
  }
  if (out.rejected_rows > kListedRows) {
    out.problems.Error(place, "... and " + std::to_string(out.rejected_rows - kListedRows) +
                                  " more rejected rows");
  }
  if (out.samples.empty() && !out.problems.HasErrors())
    out.problems.Error(place, "holds no samples");
  return out;
}

ImuCalibrationContents ReadImuSensorYamlTolerant(const std::string& path,
                                                 const std::string& place) {
  ImuCalibrationContents out;
  const auto root = LoadYamlFile(path, place, out.problems);
  if (!root) return out;
  const YamlFields fields(place, out.problems);
  const YAML::Node type = (*root)["sensor_type"];
  if (type && type.IsScalar() && type.Scalar() != "imu") {
    fields.Error(type, "sensor_type is '" + type.Scalar() + "', expected 'imu'");
    return out;
  }
  ImuCalibration& calib = out.calibration;
  bool complete = true;
  const auto read = [&](const char* key, double& value) {
    const auto v = fields.Number(*root, key, "imu0");
    if (!v) {
      complete = false;
    } else if (!(*v >= 0)) {
      fields.Error((*root)[key], std::string("imu0.") + key + " must not be negative");
      complete = false;
    } else {
      value = *v;
    }
  };
  read("gyroscope_noise_density", calib.noise.gyro_noise_density);
  read("gyroscope_random_walk", calib.noise.gyro_random_walk);
  read("accelerometer_noise_density", calib.noise.accel_noise_density);
  read("accelerometer_random_walk", calib.noise.accel_random_walk);
  read("rate_hz", calib.rate_hz);
  if (const auto m = fields.Matrix4(*root, "T_BS", "imu0")) {
    try {
      calib.body_from_imu = IsometryFromMatrix(*m, "imu0.T_BS");
    } catch (const InputError& e) {
      fields.Error((*root)["T_BS"], e.what());
      complete = false;
    }
  } else {
    complete = false;
  }
  calib.known = complete;
  return out;
}

void WriteImuCsv(const std::string& path, const std::vector<ImuSample>& samples) {
  std::ofstream out = OpenForWriting(path);
  out << kCsvHeader << '\n';
  for (const ImuSample& s : samples) {
    out << s.t_ns;
    for (int i = 0; i < 3; ++i) out << ',' << FormatDouble(s.gyro_rad_s[i]);
    for (int i = 0; i < 3; ++i) out << ',' << FormatDouble(s.accel_m_s2[i]);
    out << '\n';
  }
  CloseChecked(out, path);
}

void WriteImuSensorYaml(const std::string& path, const ImuCalibration& calibration) {
  std::ofstream out = OpenForWriting(path);
  const Eigen::Matrix4d m = calibration.body_from_imu.matrix();
  out << "sensor_type: imu\ncomment: flue\nT_BS:\n  cols: 4\n  rows: 4\n  data: [";
  for (int i = 0; i < 16; ++i) out << (i ? ", " : "") << FormatDouble(m(i / 4, i % 4));
  const auto number = [](double v) {
    std::string text = FormatDouble(v);  // a '.' before the exponent: YAML 1.1 floats
    if (text.find('e') != std::string::npos && text.find('.') == std::string::npos)
      text.insert(text.find('e'), ".0");
    return text;
  };
  const ImuNoise& n = calibration.noise;
  out << "]\nrate_hz: " << number(calibration.rate_hz)
      << "\ngyroscope_noise_density: " << number(n.gyro_noise_density)
      << "\ngyroscope_random_walk: " << number(n.gyro_random_walk)
      << "\naccelerometer_noise_density: " << number(n.accel_noise_density)
      << "\naccelerometer_random_walk: " << number(n.accel_random_walk) << '\n';
  CloseChecked(out, path);
}

}  // namespace flue::io
