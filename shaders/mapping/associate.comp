#version 460
// Paper step 5a: pair each measurement of the current scan with the surfel the index map (rendered
// at the new pose) puts in its pixel. Compatible (|n_s . (v - p_s)| < max_distance_m and normals
// within acos(min_normal_cos)): the measurement bids for that surfel; the closest bid wins
// (atomicMin(distance bits << 32 | pixel)). Otherwise the measurement creates a new surfel, and a
// surfel that the measurement's ray passed through (in front of it) is marked as contradicted.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#include "suma/shaders/layouts.h"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { UpdateParams p; } pc;

layout(std430, binding = 0) readonly buffer DataVertices { vec4 data_vertices[]; };
layout(std430, binding = 1) readonly buffer DataNormals { vec4 data_normals[]; };
layout(std430, binding = 2) readonly buffer ModelIndices { uint model_indices[]; };
layout(std430, binding = 3) buffer Surfels { Surfel surfels[]; };
layout(std430, binding = 4) readonly buffer ViewPoses { mat4 view_poses[]; };  // T_view_scan
layout(std430, binding = 5) buffer Claims { uint64_t claims[]; };  // cleared to ~0
layout(std430, binding = 6) writeonly buffer Assoc { uint assoc[]; };
layout(std430, binding = 7) readonly buffer Constants { MapConstants k; };

void main() {
  uint pix = gl_GlobalInvocationID.x;
  if (pix >= pc.p.image.width * pc.p.image.height) return;
  vec4 v = data_vertices[pix];
  vec4 n = data_normals[pix];
  if (v.w <= 0.0 || n.w <= 0.0) {
    assoc[pix] = SUMA_ASSOC_NONE;
    return;
  }
  uint si = model_indices[pix];
  if (si == SUMA_INVALID_INDEX) {
    assoc[pix] = SUMA_ASSOC_CREATE;
    return;
  }
  Surfel s = surfels[si];
  mat4 T = view_poses[s.pose_id];  // surfel frame -> view
  vec3 c = (T * vec4(s.position.xyz, 1.0)).xyz;
  vec3 ns = mat3(T) * s.normal.xyz;
  float d = abs(dot(ns, v.xyz - c));
  if (d < k.max_distance_m && dot(ns, n.xyz) >= k.min_normal_cos) {
    atomicMin(claims[si], (uint64_t(floatBitsToUint(d)) << 32) | uint64_t(pix));
    assoc[pix] = si;
    return;
  }
  if (length(c) < v.w - k.max_distance_m) atomicOr(surfels[si].flags, SUMA_SURFEL_PENALTY);
  assoc[pix] = SUMA_ASSOC_CREATE;
}
