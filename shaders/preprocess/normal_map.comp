#version 460
// Paper step 2c: normal map from the cross product of the vertical and horizontal differences
// (docs/decisions.md 38). Horizontally a central difference (left and right neighbours, wrapping
// around), one-sided where one of them is empty: mirror-symmetric, so the result does not depend on
// which side of the road the structures are. Vertically the difference to the neighbour above,
// measured better than below; the likely reason: the pixel below an object's lowest row is the
// ground in front of it (a valid return, so a difference downwards gives every object's base a
// mixed normal), while above an object there is mostly no return. Invalid (w = 0) where the pixel,
// the upper neighbour or both horizontal neighbours are empty, and in the top row.
// cross(vertical, horizontal) points towards the sensor.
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
  if (c.w <= 0.0 || px.y == 0u) { normals[pix] = vec4(0.0); return; }
  vec4 up = sumaTexelVec4(vertices, (px.y - 1u) * w + px.x);
  vec4 r = sumaTexelVec4(vertices, px.y * w + (px.x + 1u) % w);
  vec4 l = sumaTexelVec4(vertices, px.y * w + (px.x + w - 1u) % w);
  if (up.w <= 0.0 || (r.w <= 0.0 && l.w <= 0.0)) { normals[pix] = vec4(0.0); return; }
  vec3 right = r.w > 0.0 ? r.xyz : c.xyz;
  vec3 left = l.w > 0.0 ? l.xyz : c.xyz;
  vec3 n = cross(c.xyz - up.xyz, right - left);
  float len = length(n);
  if (!(len > 1e-12)) { normals[pix] = vec4(0.0); return; }
  normals[pix] = vec4(n / len, 1.0);
}
