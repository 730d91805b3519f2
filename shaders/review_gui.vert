#version 330 core
// flue-review's Dear ImGui draw lists: window pixels, texture coordinates and
// a per-vertex colour (8-bit RGBA, normalised by the attribute setup).
layout(location = 0) in vec2 position;
layout(location = 1) in vec2 uv;
layout(location = 2) in vec4 colour;

uniform mat4 clip_from_window;

out vec2 v_uv;
out vec4 v_colour;

void main() {
  v_uv = uv;
  v_colour = colour;
  gl_Position = clip_from_window * vec4(position, 0.0, 1.0);
}
