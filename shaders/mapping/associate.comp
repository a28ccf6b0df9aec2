#version 460
// Paper step 5b: pair each measurement of the current scan with the surfel the index map (rendered
// at the new pose) puts in its pixel. Compatible (|n_s . (v - p_s)| < max_distance_m and normals
// within acos(min_normal_cos)): the measurement bids for that surfel; the closest bid wins
// (atomicMin(distance bits << 32 | pixel)). Otherwise the measurement creates a new surfel, and a
// surfel that the measurement's ray passed through (in front of it) is marked as contradicted.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"
#include "suma/shaders/geometry.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { UpdateParams p; } pc;

// Read-only inputs as texels (texels.glsl). The index map (rendered at the new pose, points_only)
// holds each pixel's surfel centre and normal in the view frame, the normal's w its radius: two
// texels per pixel instead of the surfel's position, normal, meta and its pose's four.
layout(binding = 0) uniform usamplerBuffer data_vertices;
layout(binding = 1) uniform usamplerBuffer data_normals;
layout(binding = 2) uniform usamplerBuffer model_indices;
layout(std430, binding = 3) buffer Surfels { Surfel surfels[]; };  // flags |= penalty
layout(binding = 4) uniform usamplerBuffer model_vertices;  // vec4[]: centre (view frame), range
layout(std430, binding = 5) buffer Claims { uint64_t claims[]; };  // cleared to ~0
layout(std430, binding = 6) writeonly buffer Assoc { uint assoc[]; };
layout(binding = 7) uniform usamplerBuffer constants;      // MapConstants
layout(binding = 8) uniform usamplerBuffer model_normals;  // vec4[]: normal (view frame), radius

// The surfel centred in one of the 8 neighbouring pixels (horizontal wrap-around) that is compatible
// with measurement (v, n) and whose disc covers v (in-plane distance within its radius); the one with
// the smallest point-to-plane distance, the first in row-major order on a tie. SUMA_INVALID_INDEX: none.
// best_d: its point-to-plane distance (the bid).
uint coveringNeighbour(uint pix, vec3 v, vec3 n, MapConstants k, out float best_d) {
  int W = int(pc.p.image.width), H = int(pc.p.image.height);
  int u0 = int(pix % pc.p.image.width), v0 = int(pix / pc.p.image.width);
  uint best = SUMA_INVALID_INDEX;
  best_d = k.max_distance_m;
  // Only a surfel no coarser than this measurement would be explains it: seen closer than when its
  // neighbours were made, a surface gets its finer surfels as before.
  float r = sumaMeasurementRadius(v, n, k.pixel_angle_rad, k.min_radius_m, k.max_radius_m);
  for (int dy = -1; dy <= 1; ++dy) {
    int row = v0 + dy;
    if (row < 0 || row >= H) continue;
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      uint q = uint(row * W + (u0 + dx + W) % W);
      uint si = sumaTexelUint(model_indices, q);
      if (si == SUMA_INVALID_INDEX) continue;
      vec4 model_n = sumaTexelVec4(model_normals, q);  // w: the surfel's radius
      if (model_n.w > r) continue;  // first, before the centre: the common rejection
      vec3 c = sumaTexelVec4(model_vertices, q).xyz;
      vec3 ns = model_n.xyz;
      vec3 e = v - c;
      float along = dot(ns, e);
      float d = abs(along);
      if (!(d < best_d) || dot(ns, n) < k.min_normal_cos) continue;
      if (dot(e, e) - along * along > model_n.w * model_n.w) continue;
      best = si;
      best_d = d;
    }
  }
  return best;
}

void main() {
  uint pix = gl_GlobalInvocationID.x;
  if (pix >= pc.p.image.width * pc.p.image.height) return;
  vec4 v = sumaTexelVec4(data_vertices, pix);
  vec4 n = sumaTexelVec4(data_normals, pix);
  if (v.w <= 0.0 || n.w <= 0.0) {
    assoc[pix] = SUMA_ASSOC_NONE;
    return;
  }
  uint si = sumaTexelUint(model_indices, pix);
  MapConstants k = sumaMapConstants(constants);
  if (si == SUMA_INVALID_INDEX) {
    // No surfel centre in this pixel: a compatible surfel centred in a neighbouring pixel whose disc
    // covers the measurement explains it as well (without this, the map gains surfels wherever the
    // centres are sparser than the pixels, on every pass; docs/decisions.md 54).
    float dn;
    si = coveringNeighbour(pix, v.xyz, n.xyz, k, dn);
    if (si != SUMA_INVALID_INDEX) {
      // Bit 63 marks a neighbour's bid: a measurement in the surfel's own pixel always wins over it,
      // and a neighbour that wins only confirms the surfel (update.comp).
      atomicMin(claims[si], (uint64_t(floatBitsToUint(dn) | SUMA_BID_NEIGHBOUR) << 32) | uint64_t(pix));
      assoc[pix] = si;
      return;
    }
    assoc[pix] = SUMA_ASSOC_CREATE;
    return;
  }
  vec3 c = sumaTexelVec4(model_vertices, pix).xyz;  // the surfel in the view frame
  vec3 ns = sumaTexelVec4(model_normals, pix).xyz;
  float d = abs(dot(ns, v.xyz - c));
  if (d < k.max_distance_m && dot(ns, n.xyz) >= k.min_normal_cos) {
    atomicMin(claims[si], (uint64_t(floatBitsToUint(d)) << 32) | uint64_t(pix));
    assoc[pix] = si;
    return;
  }
  if (length(c) < v.w - k.max_distance_m) atomicOr(surfels[si].flags, SUMA_SURFEL_PENALTY);
  assoc[pix] = SUMA_ASSOC_CREATE;
}
