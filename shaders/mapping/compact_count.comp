#version 460
// Paper step 5e, compaction part 1: live surfels per workgroup, of slots [first, first + num_items).
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"
#include "suma/shaders/prefix.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { ScanParams p; } pc;

layout(binding = 0) uniform usamplerBuffer surfels;  // Surfel[] as texels (texels.glsl)
layout(std430, binding = 1) writeonly buffer GroupCounts { uint group_counts[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  bool alive = i < pc.p.num_items &&
               (sumaSurfelMeta(surfels, pc.p.first + i).SUMA_META_FLAGS & SUMA_SURFEL_ALIVE) != 0u;
  uint flag = alive ? 1u : 0u;
  uint before = sumaExclusivePrefix(flag);
  if (gl_LocalInvocationIndex == SUMA_WG_1D - 1) group_counts[gl_WorkGroupID.x] = before + flag;
}
