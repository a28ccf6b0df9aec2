#version 460
// Exclusive prefix sum of per-workgroup counts in one workgroup: offsets[g] = base + sum of counts
// before g; offsets[num_groups] = base + total. Fixed order: deterministic.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"
#include "suma/shaders/prefix.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { ScanParams p; } pc;

layout(binding = 0) uniform usamplerBuffer group_counts;  // uint[] as texels (texels.glsl)
layout(std430, binding = 1) writeonly buffer Offsets { uint offsets[]; };

void main() {
  uint lid = gl_LocalInvocationIndex;
  uint per = (pc.p.num_groups + SUMA_WG_1D - 1) / SUMA_WG_1D;  // consecutive groups per invocation
  uint first = lid * per;
  uint sum = 0u;
  for (uint g = first; g < min(first + per, pc.p.num_groups); ++g) sum += sumaTexelUint(group_counts, g);
  uint before = pc.p.base + sumaExclusivePrefix(sum);
  for (uint g = first; g < min(first + per, pc.p.num_groups); ++g) {
    offsets[g] = before;
    before += sumaTexelUint(group_counts, g);
  }
  if (lid == SUMA_WG_1D - 1) offsets[pc.p.num_groups] = before;
}
