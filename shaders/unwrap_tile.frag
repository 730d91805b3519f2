#version 330 core
// Colour and deviation as two render targets of the same pass, so both layers
// see the same visible surface.
in vec3 v_colour;
in float v_value;
in vec2 v_tex;

uniform bool textured;      // colour from `atlas` at v_tex instead of v_colour
uniform sampler2D atlas;    // RGB, uploaded top row first

layout(location = 0) out vec4 colour_out;
layout(location = 1) out float value_out;

void main() {
  colour_out = vec4(textured ? texture(atlas, v_tex).rgb : v_colour, 1.0);
  value_out = v_value;
}
