#version 460
// Offload, part 2: kept surfels to dst[keep_offsets[g] + rank], order kept (as compaction);
// offloaded ones right after all kept ones, dst[kept total + far_offsets[g] + rank], order kept,
// so that the host downloads them as one range.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"
#include "suma/shaders/prefix.glsl"
#include "suma/shaders/offload.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { OffloadParams p; } pc;

// Inputs as texels (texels.glsl).
layout(binding = 0) uniform usamplerBuffer src;  // Surfel[]
layout(binding = 1) uniform usamplerBuffer far;  // uint[] per pose
layout(binding = 2) uniform usamplerBuffer keep_offsets;
layout(binding = 3) uniform usamplerBuffer far_offsets;
layout(std430, binding = 4) writeonly buffer Dst { Surfel dst[]; };
layout(std430, binding = 5) buffer BlockBounds { uint block_bounds[]; };  // of the kept range, cleared to 0

void main() {
  uint i = gl_GlobalInvocationID.x;
  uint c = SUMA_OFFLOAD_DEAD;
  Surfel s;
  if (i < pc.p.num_items) {
    s = sumaSurfel(src, i);
    bool far_pose = s.pose_id < pc.p.num_poses && sumaTexelUint(far, s.pose_id) != 0u;
    c = sumaOffloadClass(s.flags, s.updated, far_pose, pc.p.active_since);
  }
  uint packed = (c == SUMA_OFFLOAD_KEEP ? 1u : 0u) | (c == SUMA_OFFLOAD_MOVE ? 1u << 16 : 0u);
  uint before = sumaExclusivePrefix(packed);
  uint g = gl_WorkGroupID.x;
  if (c == SUMA_OFFLOAD_KEEP) {
    uint slot = sumaTexelUint(keep_offsets, g) + (before & 0xFFFFu);
    dst[slot] = s;
    atomicMax(block_bounds[slot / SUMA_WG_1D], s.updated);
  } else if (c == SUMA_OFFLOAD_MOVE) {
    dst[sumaTexelUint(keep_offsets, pc.p.num_groups) + sumaTexelUint(far_offsets, g) + (before >> 16)] = s;
  }
}
