#include "simulation/rig.h"

#include <cmath>

namespace flue::sim {

std::vector<io::CameraCalibration> SimulatedRig(const RigOptions& o) {
  const double s = o.width / 1920.0;
  std::vector<io::CameraCalibration> cams(2);
  for (int i = 0; i < 2; ++i) {
    io::CameraCalibration& c = cams[i];
    c.name = "cam" + std::to_string(i);
    // Native 1920x1200: fx = fy = 1150 px, principal point a few px off centre.
    const io::PinholeIntrinsics k{(1150.0 + 4 * i) * s, (1150.0 + 4 * i) * s,
                                  (959.5 + (i ? -6.0 : 7.0)) * s + 0.5 * (s - 1),
                                  (599.5 + (i ? 4.0 : -5.0)) * s + 0.5 * (s - 1)};
    c.camera = io::Camera(o.width, o.height, k, io::DistortionModel::kRadTan,
                          {-0.12 + 0.01 * i, 0.045, 2e-4 * (i ? -1 : 1), -1e-4});
    // Body: x forward, y left, z up. Camera x points down, y left, z forward.
    Eigen::Isometry3d body_from_cam = Eigen::Isometry3d::Identity();
    body_from_cam.linear() << 0, 0, 1, 0, 1, 0, -1, 0, 0;
    body_from_cam.translation() =
        Eigen::Vector3d(0.08, 0.0, i == 0 ? o.baseline_m / 2 : -o.baseline_m / 2);
    c.cam_from_body = body_from_cam.inverse();
    c.has_cam_from_body = true;
    c.rate_hz = o.rate_hz;
  }
  cams[1].cam_from_previous = cams[1].cam_from_body * cams[0].cam_from_body.inverse();
  return cams;
}

std::vector<Vignetting> SimulatedVignetting(const std::vector<io::CameraCalibration>& rig) {
  std::vector<Vignetting> out;
  for (std::size_t i = 0; i < rig.size(); ++i) {
    out.push_back(VignettingFor(rig[i].camera, -0.32 + 0.03 * static_cast<double>(i), 0.07, -0.02));
  }
  return out;
}

double VerticalFovRad(const io::Camera& camera) {
  return 2 * std::atan(camera.width() / 2.0 / camera.intrinsics().fx);
}

}  // namespace flue::sim
