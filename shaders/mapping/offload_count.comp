#version 460
// Paper step 5f, offload part 1 (in place, docs/decisions.md 112): per listed block, the live
// surfels that move to the host (creating pose far from the sensor, not active), and how many of a
// far pose stay (active ones). The blocks are those whose lifetimes [oldest, updated] meet a far
// pose that may still hold surfels on the GPU: nothing else is read.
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
layout(binding = 0) uniform usamplerBuffer surfels;     // Surfel[]
layout(binding = 1) uniform usamplerBuffer far;         // uint[] per pose
layout(binding = 2) uniform usamplerBuffer block_list;  // uint[]: the block of each workgroup
layout(std430, binding = 3) writeonly buffer MoveCounts { uint move_counts[]; };
// Live surfels of far poses that stay (still active): 0 means no far pose keeps a surfel on the GPU.
layout(std430, binding = 4) buffer FarKept { uint far_kept; };

void main() {
  uint i = sumaTexelUint(block_list, gl_WorkGroupID.x) * SUMA_WG_1D + gl_LocalInvocationIndex;
  uint c = SUMA_OFFLOAD_DEAD;
  bool far_pose = false;
  if (i < pc.p.num_items) {
    uvec4 meta = sumaSurfelMeta(surfels, i);
    uint pose_id = meta.SUMA_META_POSE_ID;
    far_pose = pose_id < pc.p.num_poses && sumaTexelUint(far, pose_id) != 0u;
    c = sumaOffloadClass(meta.SUMA_META_FLAGS, meta.SUMA_META_UPDATED, far_pose, pc.p.active_since);
  }
  uint kept_far = subgroupAdd(far_pose && c == SUMA_OFFLOAD_KEEP ? 1u : 0u);
  if (kept_far != 0u && subgroupElect()) atomicAdd(far_kept, kept_far);
  uint moved = c == SUMA_OFFLOAD_MOVE ? 1u : 0u;
  uint before = sumaExclusivePrefix(moved);
  if (gl_LocalInvocationIndex == SUMA_WG_1D - 1) move_counts[gl_WorkGroupID.x] = before + moved;
}
