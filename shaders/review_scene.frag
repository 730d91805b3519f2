#version 330 core
in vec3 v_colour;

layout(location = 0) out vec4 colour_out;

void main() { colour_out = vec4(v_colour, 1.0); }
