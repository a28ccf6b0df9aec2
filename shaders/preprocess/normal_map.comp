#version 460
// Paper step 2c: normal map from the cross product of the down and right neighbour differences,
// wrapping around horizontally; invalid (w = 0) where the pixel or a neighbour is empty. The order
// cross(down - v, right - v) makes normals point towards the sensor.
#extension GL_GOOGLE_include_directive : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"

layout(local_size_x = SUMA_WG_2D_X, local_size_y = SUMA_WG_2D_Y) in;

layout(push_constant) uniform Push { PixelParams p; } pc;

layout(binding = 0) uniform usamplerBuffer vertices;  // vec4[] as texels (texels.glsl)
layout(std430, binding = 1) writeonly buffer Normals { vec4 normals[]; };

void main() {
  uvec2 px = gl_GlobalInvocationID.xy;
  uint w = pc.p.image.width;
  uint h = pc.p.image.height;
  if (px.x >= w || px.y >= h) return;
  uint pix = px.y * w + px.x;
  vec4 c = sumaTexelVec4(vertices, pix);
  if (c.w <= 0.0 || px.y + 1 >= h) { normals[pix] = vec4(0.0); return; }
  vec4 r = sumaTexelVec4(vertices, px.y * w + (px.x + 1) % w);
  vec4 d = sumaTexelVec4(vertices, (px.y + 1) * w + px.x);
  if (r.w <= 0.0 || d.w <= 0.0) { normals[pix] = vec4(0.0); return; }
  vec3 n = cross(d.xyz - c.xyz, r.xyz - c.xyz);
  float len = length(n);
  if (!(len > 1e-12)) { normals[pix] = vec4(0.0); return; }
  normals[pix] = vec4(n / len, 1.0);
}
