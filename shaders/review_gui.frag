#version 330 core
in vec2 v_uv;
in vec4 v_colour;

uniform sampler2D image;

layout(location = 0) out vec4 colour_out;

void main() { colour_out = v_colour * texture(image, v_uv); }
