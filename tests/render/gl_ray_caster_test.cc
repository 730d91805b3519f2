#include "render/gl_ray_caster.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <gtest/gtest.h>

#include "io/error.h"
#include "simulation/chimney.h"
#include "simulation/flight_path.h"
#include "simulation/rig.h"

namespace flue::render {
namespace {

struct Difference {
  double beyond = 0;  // fraction of channel values more than 1 % (or 1e-3) off
  double mean = 0;    // mean absolute difference
};

Difference Compare(const cv::Mat& cpu, const cv::Mat& gl) {
  Difference d;
  std::size_t n = 0, beyond = 0;
  for (int v = 0; v < cpu.rows; ++v)
    for (int u = 0; u < cpu.cols; ++u)
      for (int c = 0; c < 3; ++c) {
        const double a = cpu.at<cv::Vec3f>(v, u)[c], b = gl.at<cv::Vec3f>(v, u)[c];
        d.mean += std::abs(a - b);
        beyond += std::abs(a - b) > std::max(1e-3, 0.01 * std::abs(a)) ? 1 : 0;
        ++n;
      }
  d.mean /= static_cast<double>(n);
  d.beyond = static_cast<double>(beyond) / static_cast<double>(n);
  return d;
}

// The GL ray caster renders what the CPU one does, on every preset with its
// defects, a ladder, soot, vignetting and motion blur: edges may fall on the
// neighbouring pixel (its angles are float), nothing else differs.
TEST(GlRayCaster, RendersWhatTheCpuRayCasterRenders) {
  auto context = CreateGlContext(GlBackend::kOsMesa);
  std::unique_ptr<GlRayCaster> caster;
  try {
    caster = std::make_unique<GlRayCaster>(*context);
  } catch (const GlFeatureMissing& e) {  // the driver's lack; a shader error fails the test
    GTEST_SKIP() << e.what();
  }
  GlRayCaster& gl = *caster;
  const auto rig = sim::SimulatedRig({480, 300, 0.2, 10});
  const auto vignetting = sim::SimulatedVignetting(rig);
  for (const std::string preset : {"mockup", "industrial", "white"}) {
    const sim::ChimneyParams params = sim::PresetParams(preset);
    const sim::Chimney chimney(params, sim::GenerateDefects(params, 9, 3));
    sim::HelixOptions helix;
    helix.vertical_fov_rad = sim::VerticalFovRad(rig[0].camera);
    const sim::HelixPath path(chimney, helix);
    for (int c = 0; c < 2; ++c) {
      const sim::RayTable rays(rig[c].camera);
      const cv::Mat gain = vignetting[c].GainImage(480, 300);
      const int camera = gl.AddCamera(rays, gain);
      for (const int blur : {1, 3}) {
        sim::ImageFormation formation;
        formation.blur_samples = blur;
        formation.exposure_s = 0.02;
        const double t = 1.3 + 0.7 * c;
        const sim::PoseAt pose = [&](double dt) {
          return path.WorldFromBody(t + dt) * rig[c].cam_from_body.inverse();
        };
        const auto t0 = std::chrono::steady_clock::now();
        const cv::Mat cpu = sim::RenderLinear(chimney, rays, pose, formation, gain);
        const auto t1 = std::chrono::steady_clock::now();
        const cv::Mat on_gl = gl.RenderLinear(chimney, camera, pose, formation);
        const auto t2 = std::chrono::steady_clock::now();
        const Difference d = Compare(cpu, on_gl);
        std::printf(
            "%s cam%d blur %d: %.4f %% of values off by > 1 %%, mean |diff| %.2g; cpu %.0f ms, gl "
            "%.0f ms\n",
            preset.c_str(), c, blur, 100 * d.beyond, d.mean,
            std::chrono::duration<double, std::milli>(t1 - t0).count(),
            std::chrono::duration<double, std::milli>(t2 - t1).count());
        EXPECT_LT(d.beyond, 0.005) << preset << " cam" << c << " blur " << blur;
        EXPECT_LT(d.mean, 1e-3) << preset << " cam" << c << " blur " << blur;
      }
    }
  }
}

}  // namespace
}  // namespace flue::render
