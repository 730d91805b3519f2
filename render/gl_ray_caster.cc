#include "render/gl_ray_caster.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "io/error.h"
#include "render/gl_functions.h"
#include "render/shader_program.h"

namespace flue::render {
namespace {

bool HasExtension(const GlFunctions& gl, const char* name) {
  GLint count = 0;
  gl.GetIntegerv(GL_NUM_EXTENSIONS, &count);
  for (GLint i = 0; i < count; ++i) {
    const auto* e =
        reinterpret_cast<const char*>(gl.GetStringi(GL_EXTENSIONS, static_cast<GLuint>(i)));
    if (e != nullptr && std::string(e) == name) return true;
  }
  return false;
}

}  // namespace

struct GlRayCaster::State {
  explicit State(GlContext& c) : context(c), gl(c) {}
  GlContext& context;
  GlFunctions gl;
  std::unique_ptr<ShaderProgram> program;
  // Buffers: params, defects, polylines, rays, gain, image.
  GLuint buffers[6] = {};
  std::size_t image_bytes = 0;

  void Upload(GLenum target, int slot, GLuint buffer, const void* data, std::size_t bytes) {
    gl.BindBuffer(target, buffer);
    // An empty buffer still needs storage to bind.
    gl.BufferData(target, static_cast<GLsizeiptr>(std::max<std::size_t>(bytes, 16)),
                  bytes > 0 ? data : nullptr, GL_DYNAMIC_DRAW);
    gl.BindBufferBase(target, static_cast<GLuint>(slot), buffer);
  }
  struct Camera {
    int width = 0, height = 0;
    GLuint rays = 0, gain = 0;
    bool has_gain = false;
  };
  std::vector<Camera> cameras;
};

GlRayCaster::GlRayCaster(GlContext& context) : state_(std::make_unique<State>(context)) {
  State& s = *state_;
  context.MakeCurrent();
  if (!s.gl.HasCompute())
    throw GlFeatureMissing("the OpenGL driver (" + context.description() +
                           ") lacks compute shaders, which the GL ray caster needs (OpenGL 4.3)");
  for (const char* extension : {"GL_ARB_compute_shader", "GL_ARB_shader_storage_buffer_object",
                                "GL_ARB_gpu_shader_fp64", "GL_ARB_gpu_shader_int64"})
    if (!HasExtension(s.gl, extension))
      throw GlFeatureMissing(std::string("the OpenGL driver (") + context.description() +
                             ") lacks " + extension + ", which the GL ray caster needs");
  s.program = std::make_unique<ShaderProgram>(s.gl, "ray_cast.comp");
  s.gl.GenBuffers(6, s.buffers);
  ThrowOnGlError(s.gl, "GlRayCaster");
}

GlRayCaster::~GlRayCaster() {
  state_->context.MakeCurrent();
  state_->gl.DeleteBuffers(6, state_->buffers);
  for (const State::Camera& c : state_->cameras) {
    state_->gl.DeleteBuffers(1, &c.rays);
    state_->gl.DeleteBuffers(1, &c.gain);
  }
}

int GlRayCaster::AddCamera(const sim::RayTable& rays, const cv::Mat& vignetting_gain) {
  State& s = *state_;
  s.context.MakeCurrent();
  State::Camera camera;
  camera.width = rays.width();
  camera.height = rays.height();
  std::vector<float> table(static_cast<std::size_t>(camera.width) * camera.height * 4, 0.0f);
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3f& r = rays.At(u, v);
      float* out = &table[(static_cast<std::size_t>(v) * camera.width + u) * 4];
      out[0] = r.x();
      out[1] = r.y();
      out[2] = r.z();
    }
  s.gl.GenBuffers(1, &camera.rays);
  s.gl.GenBuffers(1, &camera.gain);
  s.Upload(GL_SHADER_STORAGE_BUFFER, 3, camera.rays, table.data(), table.size() * sizeof(float));
  camera.has_gain = !vignetting_gain.empty();
  if (camera.has_gain) {
    if (vignetting_gain.type() != CV_32FC1 || vignetting_gain.cols != camera.width ||
        vignetting_gain.rows != camera.height || !vignetting_gain.isContinuous())
      throw Error("vignetting gain must be a continuous CV_32FC1 image of the camera's size");
    s.Upload(GL_SHADER_STORAGE_BUFFER, 4, camera.gain, vignetting_gain.data,
             vignetting_gain.total() * sizeof(float));
  } else {
    const float one = 1;
    s.Upload(GL_SHADER_STORAGE_BUFFER, 4, camera.gain, &one, sizeof one);
  }
  ThrowOnGlError(s.gl, "GlRayCaster::AddCamera");
  s.cameras.push_back(camera);
  return static_cast<int>(s.cameras.size()) - 1;
}

cv::Mat GlRayCaster::RenderLinear(const sim::Chimney& chimney, int camera_id,
                                  const sim::PoseAt& world_from_cam,
                                  const sim::ImageFormation& formation) {
  if (std::max(1, formation.supersample) != 1)
    throw Error("the GL ray caster casts one ray a pixel (supersample 1)");
  State& s = *state_;
  if (camera_id < 0 || camera_id >= static_cast<int>(s.cameras.size()))
    throw Error("GlRayCaster: no camera " + std::to_string(camera_id));
  const State::Camera& camera = s.cameras[static_cast<std::size_t>(camera_id)];
  s.context.MakeCurrent();
  const int width = camera.width, height = camera.height;
  const sim::ChimneyParams& p = chimney.params();

  // The chimney's defects (see the layout in ray_cast.comp).
  constexpr std::size_t kMaxDefects = 256;
  if (chimney.defects().size() > kMaxDefects)
    throw Error("the GL ray caster renders at most " + std::to_string(kMaxDefects) +
                " defects, the chimney has " + std::to_string(chimney.defects().size()));
  std::vector<double> defects(kMaxDefects * 12, 0.0);
  std::vector<double> points;  // (x, y) pairs
  for (std::size_t k = 0; k < chimney.defects().size(); ++k) {
    const sim::Defect& d = chimney.defects()[k];
    const double values[12] = {static_cast<double>(static_cast<int>(d.type)),
                               d.theta_min,
                               d.theta_max,
                               d.z_min,
                               d.z_max,
                               d.depth_m,
                               d.width_m,
                               d.centre.x(),
                               d.centre.y(),
                               static_cast<double>(d.id),
                               static_cast<double>(points.size() / 2),
                               static_cast<double>(d.polyline.size())};
    std::copy(values, values + 12, defects.begin() + static_cast<std::ptrdiff_t>(12 * k));
    for (const Eigen::Vector2d& q : d.polyline) points.insert(points.end(), {q.x(), q.y()});
  }
  s.Upload(GL_UNIFORM_BUFFER, 1, s.buffers[1], defects.data(), defects.size() * sizeof(double));
  s.Upload(GL_SHADER_STORAGE_BUFFER, 2, s.buffers[2], points.data(),
           points.size() * sizeof(double));
  s.gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, camera.rays);
  s.gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, camera.gain);
  const bool use_gain = formation.vignetting && camera.has_gain;
  const std::size_t image_bytes = static_cast<std::size_t>(width) * height * 4 * sizeof(float);
  s.gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, s.buffers[5]);
  if (s.image_bytes != image_bytes) {
    s.gl.BufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(image_bytes), nullptr,
                    GL_DYNAMIC_READ);
    s.image_bytes = image_bytes;
  }
  const float zero = 0;
  s.gl.ClearBufferData(GL_SHADER_STORAGE_BUFFER, GL_R32F, GL_RED, GL_FLOAT, &zero);
  s.gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, s.buffers[5]);

  const cv::Rect region = formation.RegionIn(width, height);
  const GLuint program = s.program->id();
  s.gl.UseProgram(program);
  s.gl.Uniform1i(s.gl.GetUniformLocation(program, "width"), width);
  s.gl.Uniform4i(s.gl.GetUniformLocation(program, "region"), region.x, region.y, region.width,
                 region.height);
  s.gl.Uniform1i(s.gl.GetUniformLocation(program, "defect_count"),
                 static_cast<int>(chimney.defects().size()));
  s.gl.Uniform1i(s.gl.GetUniformLocation(program, "use_gain"), use_gain ? 1 : 0);

  const double z0 = p.z_min_m;
  const int samples = std::max(1, formation.blur_samples);
  s.gl.Uniform1f(s.gl.GetUniformLocation(program, "weight"), 1.0f / static_cast<float>(samples));
  for (int i = 0; i < samples; ++i) {
    const double dt = samples == 1 ? 0.0 : formation.exposure_s * ((i + 0.5) / samples - 0.5);
    const Eigen::Isometry3d pose = world_from_cam(dt);
    std::vector<double> params = {p.shape == sim::ChimneyShape::kOctagon ? 1.0 : 0.0,
                                  p.inradius_bottom_m,
                                  p.inradius_top_m,
                                  p.full_height_m,
                                  p.z_min_m,
                                  p.z_max_m,
                                  p.ovality,
                                  p.ovality_angle_rad,
                                  p.masonry == sim::Masonry::kStonework ? 1.0 : 0.0,
                                  p.element_w_m,
                                  p.element_h_m,
                                  p.joint_m,
                                  p.joint_depth_m,
                                  p.soot ? 1.0 : 0.0,
                                  p.ladder_theta_rad ? 1.0 : 0.0,
                                  p.ladder_theta_rad.value_or(0.0),
                                  static_cast<double>(p.rusty_panel),
                                  static_cast<double>(p.door_panel),
                                  p.plain_white ? 1.0 : 0.0,
                                  p.grain,
                                  chimney.MeanRadius(z0) / chimney.InRadius(z0),
                                  std::cos(2 * p.ovality_angle_rad),
                                  std::sin(2 * p.ovality_angle_rad),
                                  formation.led_power,
                                  formation.ambient};
    const Eigen::Matrix3d r = pose.linear();
    for (int c = 0; c < 3; ++c)
      for (int row = 0; row < 3; ++row) params.push_back(r(row, c));
    for (int k = 0; k < 3; ++k) params.push_back(pose.translation()[k]);
    params.resize(40, 0.0);  // the block's 10 dvec4
    s.Upload(GL_UNIFORM_BUFFER, 0, s.buffers[0], params.data(), params.size() * sizeof(double));
    s.gl.DispatchCompute(static_cast<GLuint>((region.width + 7) / 8),
                         static_cast<GLuint>((region.height + 7) / 8), 1);
    s.gl.MemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
  }
  std::vector<float> pixels(static_cast<std::size_t>(width) * height * 4);
  s.gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, s.buffers[5]);
  s.gl.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(image_bytes),
                        pixels.data());
  ThrowOnGlError(s.gl, "GlRayCaster::RenderLinear");
  cv::Mat out(height, width, CV_32FC3);
  for (int v = 0; v < height; ++v) {
    auto* row = out.ptr<cv::Vec3f>(v);
    const float* in = &pixels[static_cast<std::size_t>(v) * width * 4];
    for (int u = 0; u < width; ++u) row[u] = cv::Vec3f(in[4 * u], in[4 * u + 1], in[4 * u + 2]);
  }
  return out;
}

}  // namespace flue::render
