#version 460
// Paper step 2b: resolve the winning point of every pixel into the vertex map and the index map.
// vertex = (x, y, z, range) in the view frame, range 0 where the pixel is empty.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/projection.glsl"

layout(local_size_x = SUMA_WG_2D_X, local_size_y = SUMA_WG_2D_Y) in;

layout(push_constant) uniform Push { ProjectParams p; } pc;

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) readonly buffer Keys { uint64_t keys[]; };
layout(std430, binding = 2) writeonly buffer Vertices { vec4 vertices[]; };
layout(std430, binding = 3) writeonly buffer Indices { uint indices[]; };

void main() {
  uvec2 px = gl_GlobalInvocationID.xy;
  if (px.x >= pc.p.image.width || px.y >= pc.p.image.height) return;
  uint pix = px.y * pc.p.image.width + px.x;
  uint64_t key = keys[pix];
  if (key == ~uint64_t(0)) {
    vertices[pix] = vec4(0.0);
    indices[pix] = SUMA_INVALID_INDEX;
    return;
  }
  uint idx = uint(key & 0xFFFFFFFFul);
  vec3 q = sumaDeskew(points[idx].xyz, pc.p.deskew_v, pc.p.deskew_w);
  vertices[pix] = vec4(q, uintBitsToFloat(uint(key >> 32)));
  indices[pix] = idx;
}
