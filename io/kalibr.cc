#include "io/kalibr.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "io/error.h"
#include "io/rigid.h"
#include "io/text_lines.h"
#include "io/yaml_fields.h"

namespace flue::io {

namespace {

// Transform field; problems are recorded by `fields` or here for a bad rotation.
std::optional<Eigen::Isometry3d> ReadTransform(const YamlFields& fields, const YAML::Node& parent,
                                               const std::string& key, const std::string& context) {
  const auto m = fields.Matrix4(parent, key, context);
  if (!m) return std::nullopt;
  try {
    return IsometryFromMatrix(*m, context + "." + key);
  } catch (const InputError& e) {
    fields.Error(parent[key], e.what());
    return std::nullopt;
  }
}

// The intrinsic part shared by both formats; `coeffs_key` differs between them.
std::optional<Camera> ReadCameraModel(const YamlFields& fields, const YAML::Node& node,
                                      const std::string& context, const std::string& coeffs_key) {
  const auto model_name = fields.String(node, "camera_model", context);
  if (model_name && *model_name != "pinhole") {
    fields.Error(node["camera_model"], context + ".camera_model: '" + *model_name +
                                           "' is not supported (flue reads pinhole cameras)");
    return std::nullopt;
  }
  const auto intrinsics = fields.Numbers(node, "intrinsics", context, 4);
  const auto resolution = fields.Numbers(node, "resolution", context, 2);
  const auto distortion_name = fields.String(node, "distortion_model", context);
  std::optional<DistortionModel> model;
  if (distortion_name) {
    model = ParseDistortionModel(*distortion_name);
    if (!model) {
      fields.Error(node["distortion_model"],
                   context + ".distortion_model: '" + *distortion_name +
                       "' is not supported (use radtan, equidistant or none)");
    }
  }
  const int count = model ? CoefficientCount(*model) : -1;
  std::optional<std::vector<double>> coeffs;
  if (model && *model == DistortionModel::kNone && !node[coeffs_key]) {
    coeffs = std::vector<double>();
  } else {
    coeffs = fields.Numbers(node, coeffs_key, context, count);
  }
  if (!model_name || !intrinsics || !resolution || !model || !coeffs) return std::nullopt;
  const double w = (*resolution)[0], h = (*resolution)[1];
  if (!(w > 0 && h > 0 && w <= 100000 && h <= 100000) || w != std::floor(w) || h != std::floor(h)) {
    fields.Error(node["resolution"],
                 context + ".resolution: expected two positive integers up to 100000");
    return std::nullopt;
  }
  const auto& k = *intrinsics;
  try {
    Camera camera(static_cast<int>(w), static_cast<int>(h), {k[0], k[1], k[2], k[3]}, *model,
                  *coeffs);
    if (!camera.Contains({k[2], k[3]})) {
      fields.Error(node["intrinsics"], context + ".intrinsics: principal point (" +
                                           FormatDouble(k[2]) + ", " + FormatDouble(k[3]) +
                                           ") lies outside the " + std::to_string(camera.width()) +
                                           "x" + std::to_string(camera.height()) + " image");
      return std::nullopt;
    }
    return camera;
  } catch (const InputError& e) {
    fields.Error(node, context + ": " + e.what());
    return std::nullopt;
  }
}

}  // namespace

CalibrationContents ReadCamchainTolerant(const std::string& path, const std::string& place) {
  CalibrationContents out;
  const auto root = LoadYamlFile(path, place, out.problems);
  if (!root) return out;
  const YamlFields fields(place, out.problems);
  for (int index = 0;; ++index) {
    const std::string name = "cam" + std::to_string(index);
    const YAML::Node node = (*root)[name];
    if (!node) break;
    if (!node.IsMap()) {
      fields.Error(node, name + ": expected a mapping of camera fields");
      break;
    }
    CameraCalibration calib;
    calib.name = name;
    const auto camera = ReadCameraModel(fields, node, name, "distortion_coeffs");
    if (node["T_cam_imu"]) {
      const auto t = ReadTransform(fields, node, "T_cam_imu", name);
      calib.has_cam_from_body = t.has_value();
      if (t) calib.cam_from_body = *t;
    }
    if (node["T_cn_cnm1"]) {
      calib.cam_from_previous = ReadTransform(fields, node, "T_cn_cnm1", name);
    } else if (index > 0 && !node["T_cam_imu"]) {
      fields.Error(node, name + ": missing key 'T_cn_cnm1' (its pose relative to cam" +
                             std::to_string(index - 1) + ")");
    }
    if (node["timeshift_cam_imu"]) {
      if (const auto s = fields.Number(node, "timeshift_cam_imu", name)) {
        calib.timeshift_cam_imu_s = *s;
      }
    }
    if (camera) {
      calib.camera = *camera;
      out.cameras.push_back(calib);
    }
  }
  if (out.cameras.empty() && !out.problems.HasErrors()) {
    out.problems.Error(place, "no camera entries (expected keys cam0, cam1, ...)");
  }
  return out;
}

CalibrationContents ReadEurocSensorYamlTolerant(const std::string& path, const std::string& place,
                                                const std::string& name) {
  CalibrationContents out;
  const auto root = LoadYamlFile(path, place, out.problems);
  if (!root) return out;
  const YamlFields fields(place, out.problems);
  if ((*root)["sensor_type"] && (*root)["sensor_type"].IsScalar() &&
      (*root)["sensor_type"].Scalar() != "camera") {
    fields.Error((*root)["sensor_type"],
                 "sensor_type is '" + (*root)["sensor_type"].Scalar() + "', expected 'camera'");
    return out;
  }
  CameraCalibration calib;
  calib.name = name;
  const auto camera = ReadCameraModel(fields, *root, name, "distortion_coefficients");
  if (const auto body_from_cam = ReadTransform(fields, *root, "T_BS", name)) {
    calib.cam_from_body = body_from_cam->inverse();
    calib.has_cam_from_body = true;
  }
  if ((*root)["rate_hz"]) {
    if (const auto rate = fields.Number(*root, "rate_hz", name)) calib.rate_hz = *rate;
  }
  if (camera) {
    calib.camera = *camera;
    out.cameras.push_back(calib);
  }
  return out;
}

std::vector<CameraCalibration> ReadCamchain(const std::string& path) {
  CalibrationContents contents = ReadCamchainTolerant(path, path);
  contents.problems.ThrowIfErrors(path);
  return std::move(contents.cameras);
}

namespace {

// Shortest round-trip text that YAML 1.1 readers (PyYAML, so Kalibr's own tools)
// also take as a float: their exponent form needs a '.' in the mantissa.
std::string YamlNumber(double value) {
  std::string text = FormatDouble(value);
  const std::size_t e = text.find('e');
  if (e != std::string::npos && text.find('.') == std::string::npos) text.insert(e, ".0");
  return text;
}

void EmitMatrixRows(YAML::Emitter& out, const Eigen::Matrix4d& m) {
  out << YAML::BeginSeq;
  for (int r = 0; r < 4; ++r) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int c = 0; c < 4; ++c) out << YamlNumber(m(r, c));
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
}

void EmitFlow(YAML::Emitter& out, const std::vector<double>& values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double v : values) out << YamlNumber(v);
  out << YAML::EndSeq;
}

void EmitIntrinsics(YAML::Emitter& out, const Camera& camera, const std::string& coeffs_key,
                    const std::string& model_name) {
  const auto& k = camera.intrinsics();
  out << YAML::Key << "camera_model" << YAML::Value << "pinhole";
  out << YAML::Key << "intrinsics" << YAML::Value;
  EmitFlow(out, {k.fx, k.fy, k.cx, k.cy});
  out << YAML::Key << "distortion_model" << YAML::Value << model_name;
  out << YAML::Key << coeffs_key << YAML::Value;
  EmitFlow(out, camera.coeffs());
  out << YAML::Key << "resolution" << YAML::Value << YAML::Flow << YAML::BeginSeq << camera.width()
      << camera.height() << YAML::EndSeq;
}

void WriteYaml(const std::string& path, const YAML::Emitter& emitter) {
  if (!emitter.good()) throw IoError(path + ": YAML emitter failed: " + emitter.GetLastError());
  std::ofstream out = OpenForWriting(path);
  out << emitter.c_str() << '\n';
  CloseChecked(out, path);
}

}  // namespace

void WriteCamchain(const std::string& path, const std::vector<CameraCalibration>& cameras) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const CameraCalibration& cam = cameras[i];
    out << YAML::Key << "cam" + std::to_string(i) << YAML::Value << YAML::BeginMap;
    if (cam.has_cam_from_body) {
      out << YAML::Key << "T_cam_imu" << YAML::Value;
      EmitMatrixRows(out, cam.cam_from_body.matrix());
    }
    if (i > 0 && cam.cam_from_previous) {
      out << YAML::Key << "T_cn_cnm1" << YAML::Value;
      EmitMatrixRows(out, cam.cam_from_previous->matrix());
    }
    if (i > 0) {
      out << YAML::Key << "cam_overlaps" << YAML::Value << YAML::Flow << YAML::BeginSeq
          << static_cast<int>(i - 1) << YAML::EndSeq;
    }
    EmitIntrinsics(out, cam.camera, "distortion_coeffs", KalibrName(cam.camera.model()));
    out << YAML::Key << "rostopic" << YAML::Value << "/" + cam.name + "/image_raw";
    out << YAML::Key << "timeshift_cam_imu" << YAML::Value << YamlNumber(cam.timeshift_cam_imu_s);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  WriteYaml(path, out);
}

void WriteEurocSensorYaml(const std::string& path, const CameraCalibration& camera) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "sensor_type" << YAML::Value << "camera";
  out << YAML::Key << "comment" << YAML::Value << camera.name;
  const Eigen::Matrix4d body_from_cam = camera.cam_from_body.inverse().matrix();
  out << YAML::Key << "T_BS" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "cols" << YAML::Value << 4 << YAML::Key << "rows" << YAML::Value << 4;
  out << YAML::Key << "data" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 16; ++i) out << YamlNumber(body_from_cam(i / 4, i % 4));
  out << YAML::EndSeq << YAML::EndMap;
  if (camera.rate_hz > 0)
    out << YAML::Key << "rate_hz" << YAML::Value << YamlNumber(camera.rate_hz);
  const DistortionModel model = camera.camera.model();
  EmitIntrinsics(out, camera.camera, "distortion_coefficients",
                 model == DistortionModel::kRadTan ? "radial-tangential" : KalibrName(model));
  out << YAML::EndMap;
  WriteYaml(path, out);
}

}  // namespace flue::io
