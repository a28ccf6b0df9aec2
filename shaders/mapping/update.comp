#version 460
// Paper step 5c: the winning measurement of each surfel updates it. Stability rises by the log-odds
// of p_stable exp(-a^2/sigma_a^2) exp(-d^2/sigma_d^2) (a: angle between the normals, d: point-to-plane
// distance), bounded; position and normal become the radius-weighted average (weights 1/r^2) only when
// the measurement's radius is smaller than the surfel's.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"
#include "suma/shaders/geometry.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { UpdateParams p; } pc;

// Read-only inputs as texels (texels.glsl). Binding 8 is the surfel buffer of binding 4 again:
// each surfel is read and written only by the invocation whose claim won it.
layout(binding = 0) uniform usamplerBuffer data_vertices;
layout(binding = 1) uniform usamplerBuffer data_normals;
layout(binding = 2) uniform usamplerBuffer assoc;
layout(binding = 3) uniform usamplerBuffer claims;  // uint64_t[]
layout(std430, binding = 4) writeonly buffer Surfels { Surfel surfels[]; };
layout(binding = 5) uniform usamplerBuffer view_poses;  // mat4 T_view_scan[]
layout(binding = 6) uniform usamplerBuffer constants;  // MapConstants
layout(std430, binding = 7) buffer BlockBounds { uint block_bounds[]; };
layout(binding = 8) uniform usamplerBuffer surfel_texels;
layout(binding = 9) uniform usamplerBuffer bound_texels;  // binding 7 again, read as texels

float logOdds(float p) { return log(p / (1.0 - p)); }

void main() {
  uint pix = gl_GlobalInvocationID.x;
  if (pix >= pc.p.image.width * pc.p.image.height) return;
  uint si = sumaTexelUint(assoc, pix);
  if (si >= SUMA_ASSOC_CREATE) return;
  uvec2 claim = sumaTexelU64Words(claims, si);
  if (claim.x != pix) return;  // another measurement won this surfel
  // A winning bid from a neighbouring pixel confirms the surfel (stability, update time) but does
  // not move it: its measurement lies off the surfel's own ray (docs/decisions.md 54).
  bool own_pixel = (claim.y & SUMA_BID_NEIGHBOUR) == 0u;
  MapConstants k = sumaMapConstants(constants);
  Surfel s;
  s.position = sumaSurfelPosition(surfel_texels, si);
  s.normal = sumaSurfelNormal(surfel_texels, si);
  mat4 T_view_surfel = sumaTexelMat4(view_poses, sumaSurfelMeta(surfel_texels, si).SUMA_META_POSE_ID);
  mat4 T_surfel_view = sumaRigidInverse(T_view_surfel);
  vec3 vv = sumaTexelVec4(data_vertices, pix).xyz;  // view frame, for the radius
  vec3 nv = sumaTexelVec4(data_normals, pix).xyz;
  vec3 v = (T_surfel_view * vec4(vv, 1.0)).xyz;  // measurement, surfel frame
  vec3 n = normalize(mat3(T_surfel_view) * nv);
  float r = sumaMeasurementRadius(vv, nv, k.pixel_angle_rad, k.min_radius_m, k.max_radius_m);

  float d = dot(s.normal.xyz, v - s.position.xyz);
  float a = acos(clamp(dot(s.normal.xyz, n), -1.0, 1.0));
  float p = k.p_stable * exp(-a * a * k.inv_sigma_angle2) * exp(-d * d * k.inv_sigma_dist2);
  s.normal.w = clamp(s.normal.w + logOdds(p), -k.stability_max, k.stability_max);
  if (own_pixel && r < s.position.w) {
    float ws = 1.0 / (s.position.w * s.position.w);
    float wm = 1.0 / (r * r);
    s.position.xyz = (ws * s.position.xyz + wm * v) / (ws + wm);
    s.normal.xyz = normalize(ws * s.normal.xyz + wm * n);
    s.position.w = r;
  }
  // Only what changes is stored (pose_id, created and flags stay).
  surfels[si].position = s.position;
  surfels[si].normal = s.normal;
  surfels[si].updated = pc.p.scan;
  // Raised once per block: a bound read at the scan already (even a stale read is at most the
  // true one) means the atomic would change nothing; an atomic is a loop over the lanes on lavapipe.
  uint block = si / SUMA_WG_1D;
  if (sumaTexelUint(bound_texels, block) < pc.p.scan) atomicMax(block_bounds[block], pc.p.scan);
}
