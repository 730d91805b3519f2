#version 330 core
// flue-review's 3D view: the preview mesh, defect markers and paths, in the
// world frame of the mesh, coloured per vertex (lighting baked in on the CPU).
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 colour;

uniform mat4 clip_from_world;

out vec3 v_colour;

void main() {
  gl_Position = clip_from_world * vec4(position, 1.0);
  v_colour = colour;
}
