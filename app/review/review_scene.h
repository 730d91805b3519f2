#pragma once

// flue-review's 3D view: the project's mesh (a preview, see PreviewMesh) drawn
// with flat shading baked into the vertex colours. GL types stay in the .cc so
// that the window code (GLFW's GL header) and flue's loader (glcorearb) never
// meet in one translation unit.

#include <functional>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "io/mesh.h"

namespace flue::review {

class Scene3d {
 public:
  // Needs the window's GL 3.3 context current; `proc_address` loads entry
  // points (glfwGetProcAddress). Throws flue::Error when the driver lacks one
  // or the shaders do not build.
  explicit Scene3d(std::function<void*(const char*)> proc_address);
  ~Scene3d();
  Scene3d(const Scene3d&) = delete;
  Scene3d& operator=(const Scene3d&) = delete;

  // Uploads the mesh (one vertex per face corner, flat-shaded colours; grey
  // where the mesh has none).
  void SetMesh(const io::Mesh& mesh);
  std::size_t faces() const { return faces_; }
  // Clears colour and depth of the current framebuffer and draws.
  void Draw(const Eigen::Matrix4d& clip_from_world, int width, int height);

 private:
  struct Gl;
  std::unique_ptr<Gl> gl_;
  std::size_t faces_ = 0;
};

}  // namespace flue::review
