#version 460
// Paper step 2a: project every scan point into the W x H image; the nearest point wins its pixel.
// Depth test and winner in one 64-bit atomicMin on (range bits << 32 | point index): positive
// IEEE floats order like their bit patterns, and ties go to the lower index (deterministic).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"
#include "suma/shaders/projection.glsl"

layout(local_size_x = SUMA_WG_1D) in;

layout(push_constant) uniform Push { ProjectParams p; } pc;

layout(binding = 0) uniform usamplerBuffer points;                     // vec4[] as texels (texels.glsl)
layout(std430, binding = 1) buffer Keys { uint64_t keys[]; };          // cleared to ~0 before this pass
layout(binding = 2) uniform usamplerBuffer key_texels;                 // binding 1 again, read as texels
layout(std430, binding = 3) readonly buffer Times { float times[]; };  // per point, s after the scan

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.p.num_points) return;
  float t = pc.p.deskew_v.w == SUMA_DESKEW_TIMES ? times[i] : 0.0;
  vec3 q = sumaDeskew(sumaTexelVec4(points, i).xyz, t, pc.p.deskew_v, pc.p.deskew_w);
  uvec2 px;
  float range_m;
  if (!sumaProject(q, pc.p.image, px, range_m)) return;
  uint64_t key = (uint64_t(floatBitsToUint(range_m)) << 32) | uint64_t(i);
  // Only where the key beats the one held (keys only decrease: a value read at or below it, even a
  // stale one, means the atomic would change nothing; an atomic is a loop over the lanes on lavapipe).
  uint pix = px.y * pc.p.image.width + px.x;
  if (key < packUint2x32(sumaTexelU64Words(key_texels, pix))) atomicMin(keys[pix], key);
}
