#version 460
// Paper step 5f, offload part 2: kept surfels to dst[keep_offsets[g] + rank], order kept (as compaction);
// offloaded ones right after all kept ones, dst[kept total + far_offsets[g] + rank], order kept,
// so that the host downloads them as one range.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"
#include "suma/shaders/block_bounds.glsl"
#include "suma/shaders/prefix.glsl"
#include "suma/shaders/offload.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { OffloadParams p; } pc;

// Inputs as texels (texels.glsl).
layout(binding = 0) uniform usamplerBuffer src;  // Surfel[]
layout(binding = 1) uniform usamplerBuffer far;  // uint[] per pose
layout(binding = 2) uniform usamplerBuffer keep_offsets;
layout(binding = 3) uniform usamplerBuffer far_offsets;
// Surfel[], three uvec4 each (texels.glsl)
layout(std430, binding = 4) writeonly buffer Dst { uvec4 dst[]; };
layout(std430, binding = 5) buffer BlockBounds { uint block_bounds[]; };  // of the kept range, cleared to 0
// of the kept range, cleared to SUMA_BLOCK_EMPTY
layout(std430, binding = 6) buffer BlockOldest { uint block_oldest[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  uint c = SUMA_OFFLOAD_DEAD;
  // Moved as its three raw texels: three stores instead of one per field.
  uvec4 t0 = uvec4(0u), t1 = uvec4(0u), t2 = uvec4(0u);
  if (i < pc.p.num_items) {
    t0 = texelFetch(src, int(3u * i));
    t1 = texelFetch(src, int(3u * i + 1u));
    t2 = texelFetch(src, int(3u * i + 2u));
    uint pose_id = t2.SUMA_META_POSE_ID;
    bool far_pose = pose_id < pc.p.num_poses && sumaTexelUint(far, pose_id) != 0u;
    c = sumaOffloadClass(t2.SUMA_META_FLAGS, t2.SUMA_META_UPDATED, far_pose, pc.p.active_since);
  }
  uint packed = (c == SUMA_OFFLOAD_KEEP ? 1u : 0u) | (c == SUMA_OFFLOAD_MOVE ? 1u << 16 : 0u);
  uint before = sumaExclusivePrefix(packed);
  uint g = gl_WorkGroupID.x;
  uint keep_slot = sumaTexelUint(keep_offsets, g) + (before & 0xFFFFu);
  SUMA_RAISE_BLOCK_BOUND(block_bounds, c == SUMA_OFFLOAD_KEEP, keep_slot, t2.SUMA_META_UPDATED)
  SUMA_LOWER_BLOCK_BOUND(block_oldest, c == SUMA_OFFLOAD_KEEP, keep_slot, t2.SUMA_META_CREATED)
  if (c == SUMA_OFFLOAD_KEEP) {
    uint slot = keep_slot;
    dst[3u * slot] = t0;
    dst[3u * slot + 1u] = t1;
    dst[3u * slot + 2u] = t2;
  } else if (c == SUMA_OFFLOAD_MOVE) {
    uint slot = sumaTexelUint(keep_offsets, pc.p.num_groups) + sumaTexelUint(far_offsets, g) + (before >> 16);
    dst[3u * slot] = t0;
    dst[3u * slot + 1u] = t1;
    dst[3u * slot + 2u] = t2;
  }
}
