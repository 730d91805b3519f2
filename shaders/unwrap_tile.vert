#version 330 core
// One tile of the unwrapped wall: positions arrive in tile pixels (x right,
// y down, pixel centres at +0.5), already relative to the tile so floats keep
// sub-millimetre precision on a 100 m wall.
layout(location = 0) in vec2 position_px;
layout(location = 1) in float depth;   // 0 nearest the axis (what a camera inside sees) .. 1
layout(location = 2) in vec3 colour;   // normalised 8-bit RGB
layout(location = 3) in float value;   // the deviation layer, millimetres
layout(location = 4) in vec2 tex;      // texture coordinates, when a texture is bound

uniform vec2 tile_size_px;

out vec3 v_colour;
out float v_value;
out vec2 v_tex;

void main() {
  // y down maps to GL's window y up unflipped: glReadPixels then returns the
  // tile's top row first, as the image stores it.
  vec2 ndc = 2.0 * position_px / tile_size_px - 1.0;
  gl_Position = vec4(ndc, 2.0 * depth - 1.0, 1.0);
  v_colour = colour;
  v_value = value;
  v_tex = tex;
}
