#version 460
// Paper step 2b: resolve the winning point of every pixel into the vertex map and the index map.
// vertex = (x, y, z, range) in the view frame, range 0 where the pixel is empty.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"
#include "suma/shaders/projection.glsl"

layout(local_size_x = SUMA_WG_2D_X, local_size_y = SUMA_WG_2D_Y) in;

layout(push_constant) uniform Push { ProjectParams p; } pc;

// Inputs as texels (texels.glsl).
layout(binding = 0) uniform usamplerBuffer points;  // vec4[]
layout(binding = 1) uniform usamplerBuffer keys;    // uint64_t[]
layout(std430, binding = 2) writeonly buffer Vertices { vec4 vertices[]; };
layout(std430, binding = 3) writeonly buffer Indices { uint indices[]; };
layout(std430, binding = 4) readonly buffer Times { float times[]; };  // per point, s after the scan

void main() {
  uvec2 px = gl_GlobalInvocationID.xy;
  if (px.x >= pc.p.image.width || px.y >= pc.p.image.height) return;
  uint pix = px.y * pc.p.image.width + px.x;
  uvec2 key = sumaTexelU64Words(keys, pix);  // (low: point index, high: range bits)
  if (key == uvec2(0xFFFFFFFFu)) {
    vertices[pix] = vec4(0.0);
    indices[pix] = SUMA_INVALID_INDEX;
    return;
  }
  uint idx = key.x;
  float t = pc.p.deskew_v.w == SUMA_DESKEW_TIMES ? times[idx] : 0.0;
  vec3 q = sumaDeskew(sumaTexelVec4(points, idx).xyz, t, pc.p.deskew_v, pc.p.deskew_w);
  vertices[pix] = vec4(q, uintBitsToFloat(key.y));
  indices[pix] = idx;
}
