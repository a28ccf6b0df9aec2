#version 460
// Paper step 5b: the winning measurement of each surfel updates it. Stability rises by the log-odds
// of p_stable exp(-a^2/sigma_a^2) exp(-d^2/sigma_d^2) (a: angle between the normals, d: point-to-plane
// distance), bounded; position and normal become the radius-weighted average (weights 1/r^2) only when
// the measurement's radius is smaller than the surfel's.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/geometry.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { UpdateParams p; } pc;

layout(std430, binding = 0) readonly buffer DataVertices { vec4 data_vertices[]; };
layout(std430, binding = 1) readonly buffer DataNormals { vec4 data_normals[]; };
layout(std430, binding = 2) readonly buffer Assoc { uint assoc[]; };
layout(std430, binding = 3) readonly buffer Claims { uint64_t claims[]; };
layout(std430, binding = 4) buffer Surfels { Surfel surfels[]; };
layout(std430, binding = 5) readonly buffer ViewPoses { mat4 view_poses[]; };  // T_view_scan
layout(std430, binding = 6) readonly buffer Constants { MapConstants k; };
layout(std430, binding = 7) buffer BlockBounds { uint block_bounds[]; };

float logOdds(float p) { return log(p / (1.0 - p)); }

void main() {
  uint pix = gl_GlobalInvocationID.x;
  if (pix >= pc.p.image.width * pc.p.image.height) return;
  uint si = assoc[pix];
  if (si >= SUMA_ASSOC_CREATE) return;
  if (uint(claims[si] & 0xFFFFFFFFul) != pix) return;  // another measurement won this surfel
  Surfel s = surfels[si];
  mat4 T_view_surfel = view_poses[s.pose_id];
  mat4 T_surfel_view = sumaRigidInverse(T_view_surfel);
  vec3 v = (T_surfel_view * vec4(data_vertices[pix].xyz, 1.0)).xyz;  // measurement, surfel frame
  vec3 n = normalize(mat3(T_surfel_view) * data_normals[pix].xyz);
  vec3 vv = data_vertices[pix].xyz;  // view frame, for the radius
  float r = sumaMeasurementRadius(vv, data_normals[pix].xyz, k.pixel_angle_rad, k.min_radius_m, k.max_radius_m);

  float d = dot(s.normal.xyz, v - s.position.xyz);
  float a = acos(clamp(dot(s.normal.xyz, n), -1.0, 1.0));
  float p = k.p_stable * exp(-a * a * k.inv_sigma_angle2) * exp(-d * d * k.inv_sigma_dist2);
  s.normal.w = clamp(s.normal.w + logOdds(p), -k.stability_max, k.stability_max);
  s.updated = pc.p.scan;
  if (r < s.position.w) {
    float ws = 1.0 / (s.position.w * s.position.w);
    float wm = 1.0 / (r * r);
    s.position.xyz = (ws * s.position.xyz + wm * v) / (ws + wm);
    s.normal.xyz = normalize(ws * s.normal.xyz + wm * n);
    s.position.w = r;
  }
  surfels[si] = s;
  atomicMax(block_bounds[si / SUMA_WG_1D], pc.p.scan);
}
