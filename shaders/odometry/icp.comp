#version 460
// Paper step 3: one Gauss-Newton linearisation of the point-to-plane error with projective data
// association. Each data pixel v (sensor frame) is moved by the estimate T, projected into the model
// image, and paired with the model pixel there; pairs farther than max_distance_m or with normals
// differing by more than acos(min_normal_cos) are rejected. Residual r = n_m . (T v - v_m), Jacobian
// for the left perturbation exp(xi) T, xi = (t, w): J = (a, b) = (n_m, (T v) x n_m). Huber weights.
//
// Reduction: each invocation adds SUMA_ICP_PIXELS consecutive pixels, then subgroup sums, then the
// subgroups' sums added in subgroup order by the first invocation: one barrier per workgroup. The order
// is fixed for a device, so results repeat bit for bit; the host adds the groups in double, in order.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/projection.glsl"
#include "suma/shaders/texels.glsl"

layout(local_size_x = SUMA_ICP_WG) in;
layout(push_constant) uniform Push { IcpParams p; } pc;

// vec4 images read as texels (texels.glsl)
layout(binding = 0) uniform usamplerBuffer data_vertices;
layout(binding = 1) uniform usamplerBuffer data_normals;
layout(binding = 2) uniform usamplerBuffer model_vertices;
layout(binding = 3) uniform usamplerBuffer model_normals;
layout(std430, binding = 4) writeonly buffer Sums { float sums[]; };

// Per subgroup: AA (3 columns), AB (3 columns), BB (3 columns), ga, gb, stats (xyz), (r2, matched).
shared vec3 partial[SUMA_ICP_WG][13];  // indexed by subgroup id; sized for subgroups of one invocation

void main() {
  mat3 AA = mat3(0.0), AB = mat3(0.0), BB = mat3(0.0);
  vec3 ga = vec3(0.0), gb = vec3(0.0);
  vec4 stats = vec4(0.0);  // sum w r^2, inliers, valid, sum r^2
  float matched = 0.0;     // data points that landed on a valid model pixel (inliers or outliers)

  ImageGeometry g = pc.p.image;
  uint num_pixels = g.width * g.height;
  // Each invocation sums SUMA_ICP_PIXELS consecutive pixels, in order, before the subgroup sums:
  // the cross-lane reductions (what costs on lavapipe) run once per that many pixels.
  uint first = gl_GlobalInvocationID.x * SUMA_ICP_PIXELS;
  for (uint k = 0; k < SUMA_ICP_PIXELS; ++k) {
    uint pix = first + k;
    if (pix >= num_pixels) break;
    vec4 dv = sumaTexelVec4(data_vertices, pix);
    vec4 dn = sumaTexelVec4(data_normals, pix);
    if (!(dv.w > 0.0 && dn.w > 0.0)) continue;
    stats.z += 1.0;
    vec3 q = (pc.p.T_model_data * vec4(dv.xyz, 1.0)).xyz;
    vec3 nq = mat3(pc.p.T_model_data) * dn.xyz;
    uvec2 mp;
    float range_m;
    if (!sumaProject(q, g, mp, range_m)) continue;
    uint mpix = mp.y * g.width + mp.x;
    vec4 mv = sumaTexelVec4(model_vertices, mpix);
    vec4 mn = sumaTexelVec4(model_normals, mpix);
    if (!(mv.w > 0.0 && mn.w > 0.0)) continue;
    matched += 1.0;
    if (distance(q, mv.xyz) > pc.p.max_distance_m || dot(nq, mn.xyz) < pc.p.min_normal_cos) continue;
    float r = dot(mn.xyz, q - mv.xyz);
    float w = abs(r) <= pc.p.huber_k ? 1.0 : pc.p.huber_k / abs(r);
    vec3 a = mn.xyz;
    vec3 b = cross(q, mn.xyz);
    AA += outerProduct(w * a, a);  // column j = w a a_j
    AB += outerProduct(w * a, b);  // AB[j][i] = w a_i b_j
    BB += outerProduct(w * b, b);
    ga += (w * r) * a;
    gb += (w * r) * b;
    stats += vec4(w * r * r, 1.0, 0.0, r * r);
  }
  vec3 s[13];
  s[0] = subgroupAdd(AA[0]); s[1] = subgroupAdd(AA[1]); s[2] = subgroupAdd(AA[2]);
  s[3] = subgroupAdd(AB[0]); s[4] = subgroupAdd(AB[1]); s[5] = subgroupAdd(AB[2]);
  s[6] = subgroupAdd(BB[0]); s[7] = subgroupAdd(BB[1]); s[8] = subgroupAdd(BB[2]);
  s[9] = subgroupAdd(ga); s[10] = subgroupAdd(gb);
  s[11] = subgroupAdd(stats.xyz);
  s[12] = vec3(subgroupAdd(stats.w), subgroupAdd(matched), 0.0);
  if (subgroupElect()) {
    for (int k = 0; k < 13; ++k) partial[gl_SubgroupID][k] = s[k];
  }
  barrier();
  if (gl_LocalInvocationIndex != 0) return;
  vec3 t[13];
  for (int k = 0; k < 13; ++k) t[k] = vec3(0.0);
  for (uint sg = 0; sg < gl_NumSubgroups; ++sg) {
    for (int k = 0; k < 13; ++k) t[k] += partial[sg][k];
  }
  // Layout of SUMA_ICP_SUMS: upper triangle of H = [AA AB; AB^T BB] row-major (21), g (6), stats.
  uint o = gl_WorkGroupID.x * SUMA_ICP_SUMS;
  // t[c] is column c of AA (rows 0..2); t[3 + c] column c of AB; t[6 + c] column c of BB.
  sums[o + 0] = t[0].x; sums[o + 1] = t[1].x; sums[o + 2] = t[2].x;
  sums[o + 3] = t[3].x; sums[o + 4] = t[4].x; sums[o + 5] = t[5].x;
  sums[o + 6] = t[1].y; sums[o + 7] = t[2].y;
  sums[o + 8] = t[3].y; sums[o + 9] = t[4].y; sums[o + 10] = t[5].y;
  sums[o + 11] = t[2].z;
  sums[o + 12] = t[3].z; sums[o + 13] = t[4].z; sums[o + 14] = t[5].z;
  sums[o + 15] = t[6].x; sums[o + 16] = t[7].x; sums[o + 17] = t[8].x;
  sums[o + 18] = t[7].y; sums[o + 19] = t[8].y;
  sums[o + 20] = t[8].z;
  sums[o + 21] = t[9].x; sums[o + 22] = t[9].y; sums[o + 23] = t[9].z;
  sums[o + 24] = t[10].x; sums[o + 25] = t[10].y; sums[o + 26] = t[10].z;
  sums[o + 27] = t[11].x;
  sums[o + 28] = t[11].y;
  sums[o + 29] = t[11].z;
  sums[o + 30] = t[12].x;
  sums[o + 31] = t[12].y;
}
