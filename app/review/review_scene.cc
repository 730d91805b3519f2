#include "app/review/review_scene.h"

#include <vector>

#include <Eigen/Geometry>

#include "render/gl_context.h"
#include "render/gl_functions.h"
#include "render/shader_program.h"

namespace flue::review {
struct Scene3d::Gl {
  explicit Gl(std::function<void*(const char*)> proc)
      : context(render::GlBackend::kGlfw, std::move(proc)),
        f(context),
        program(f, "review_scene.vert", "review_scene.frag") {
    f.GenVertexArrays(1, &vao);
    f.GenBuffers(1, &vbo);
  }
  ~Gl() {
    f.DeleteBuffers(1, &vbo);
    f.DeleteVertexArrays(1, &vao);
  }
  render::BorrowedGlContext context;
  render::GlFunctions f;
  render::ShaderProgram program;
  GLuint vao = 0, vbo = 0;
};

Scene3d::Scene3d(std::function<void*(const char*)> proc_address)
    : gl_(std::make_unique<Gl>(std::move(proc_address))) {}

Scene3d::~Scene3d() = default;

void Scene3d::SetMesh(const io::Mesh& mesh) {
  const bool coloured = mesh.colors.size() == mesh.vertices.size();
  const Eigen::Vector3f light = Eigen::Vector3f(0.3f, 0.4f, 0.85f).normalized();
  std::vector<float> data;
  data.reserve(mesh.faces.size() * 18);
  for (const Eigen::Vector3i& face : mesh.faces) {
    const Eigen::Vector3f& a = mesh.vertices[static_cast<std::size_t>(face[0])];
    const Eigen::Vector3f& b = mesh.vertices[static_cast<std::size_t>(face[1])];
    const Eigen::Vector3f& c = mesh.vertices[static_cast<std::size_t>(face[2])];
    const Eigen::Vector3f n = (b - a).cross(c - a).normalized();
    const float shade = 0.35f + 0.65f * std::abs(n.dot(light));  // both sides lit
    for (int k = 0; k < 3; ++k) {
      const std::size_t i = static_cast<std::size_t>(face[k]);
      const Eigen::Vector3f p = mesh.vertices[i];
      const Eigen::Vector3f colour =
          coloured ? mesh.colors[i].cast<float>() / 255.f : Eigen::Vector3f(0.7f, 0.7f, 0.7f);
      data.insert(data.end(), {p.x(), p.y(), p.z()});
      data.insert(data.end(), {shade * colour.x(), shade * colour.y(), shade * colour.z()});
    }
  }
  render::GlFunctions& f = gl_->f;
  f.BindVertexArray(gl_->vao);
  f.BindBuffer(GL_ARRAY_BUFFER, gl_->vbo);
  f.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(),
               GL_STATIC_DRAW);
  f.EnableVertexAttribArray(0);
  f.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  f.EnableVertexAttribArray(1);
  f.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<const void*>(3 * sizeof(float)));
  f.BindVertexArray(0);
  faces_ = mesh.faces.size();
  render::ThrowOnGlError(f, "uploading the 3D view's mesh");
}

void Scene3d::Draw(const Eigen::Matrix4d& clip_from_world, int width, int height) {
  render::GlFunctions& f = gl_->f;
  f.Viewport(0, 0, width, height);
  const float background[4] = {0.12f, 0.12f, 0.13f, 1.f};
  const float far = 1.f;
  f.ClearBufferfv(GL_COLOR, 0, background);
  f.ClearBufferfv(GL_DEPTH, 0, &far);
  if (faces_ == 0) return;
  f.Enable(GL_DEPTH_TEST);
  f.DepthFunc(GL_LESS);
  f.UseProgram(gl_->program.id());
  const Eigen::Matrix4f m = clip_from_world.cast<float>();  // column-major, as GL wants
  f.UniformMatrix4fv(gl_->program.Uniform("clip_from_world"), 1, GL_FALSE, m.data());
  f.BindVertexArray(gl_->vao);
  f.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(faces_ * 3));
  f.BindVertexArray(0);
  f.UseProgram(0);
  f.Disable(GL_DEPTH_TEST);
}

}  // namespace flue::review
