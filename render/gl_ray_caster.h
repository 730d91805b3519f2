#pragma once

// The simulator's ray caster (sim::RenderLinear) as a GLSL compute shader
// (shaders/ray_cast.comp): the chimney model, the LED, the vignetting gain and
// motion blur, per pixel on the GL context's device. On OSMesa that is llvmpipe,
// which runs the shader vectorised on every core. The geometry and the lattice
// hashes are the CPU model's, in double precision and 64-bit integers; only the
// angles (atan2, tan, cos) are taken in float, as GLSL has no double
// trigonometry, so an edge can fall on the neighbouring pixel where the CPU
// model puts it within 1e-7 rad.
//
// Not yet what `flue simulate` renders with: on llvmpipe (no GPU) it is
// slower than the CPU ray caster, for the model's double and 64-bit work
// (docs/tuning.md; gl_ray_caster_test prints both). A GPU runs it as it is.

#include <memory>

#include <opencv2/core/mat.hpp>

#include "io/error.h"
#include "render/gl_context.h"
#include "simulation/renderer.h"

namespace flue::render {

// The driver lacks a feature the GL ray caster needs: a fact of the machine,
// told apart from a shader that fails to build (plain flue::Error), so a test
// may skip on this one alone.
class GlFeatureMissing : public Error {
 public:
  using Error::Error;
};

class GlRayCaster {
 public:
  // Makes `context` current. Throws GlFeatureMissing naming what the driver
  // lacks (compute shaders, 64-bit integers or doubles in shaders: OpenGL 4.3
  // with ARB_gpu_shader_int64 and ARB_gpu_shader_fp64), flue::Error when the
  // shader does not build.
  explicit GlRayCaster(GlContext& context);
  ~GlRayCaster();
  GlRayCaster(const GlRayCaster&) = delete;
  GlRayCaster& operator=(const GlRayCaster&) = delete;

  // Uploads a camera's rays and vignetting gain (CV_32FC1 of its size, or
  // empty) once; returns its id for RenderLinear.
  int AddCamera(const sim::RayTable& rays, const cv::Mat& vignetting_gain);
  // sim::RenderLinear on the GL device: linear BGR (CV_32FC3). Supersampling
  // is not offered (formation.supersample must be 1; throws flue::Error), nor
  // more than 256 defects.
  cv::Mat RenderLinear(const sim::Chimney& chimney, int camera, const sim::PoseAt& world_from_cam,
                       const sim::ImageFormation& formation);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace flue::render
