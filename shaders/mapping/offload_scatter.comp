#version 460
// Paper step 5f, offload part 2 (in place, docs/decisions.md 112): each moving surfel of a listed
// block is copied to moved[offsets[g] + rank] (slot order, one range for the host to read) and
// removed from its slot (flags cleared, as maintain removes: compaction reclaims the slot later).
// The surfels that stay do not move, and the block's bounds are rebuilt from them.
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

// Inputs as texels (texels.glsl). Binding 5 is the surfel buffer of binding 0 again: each slot is
// read and written by its own invocation only.
layout(binding = 0) uniform usamplerBuffer src;         // Surfel[]
layout(binding = 1) uniform usamplerBuffer far;         // uint[] per pose
layout(binding = 2) uniform usamplerBuffer block_list;  // uint[]: the block of each workgroup
layout(binding = 3) uniform usamplerBuffer offsets;     // uint[] per workgroup: first moved slot
// Surfel[], three uvec4 each (texels.glsl)
layout(std430, binding = 4) writeonly buffer Moved { uvec4 moved[]; };
layout(std430, binding = 5) writeonly buffer SurfelWords { uint surfel_words[]; };  // 12 per surfel
layout(std430, binding = 6) buffer BlockBounds { uint block_bounds[]; };
layout(std430, binding = 7) buffer BlockOldest { uint block_oldest[]; };

void main() {
  uint block = sumaTexelUint(block_list, gl_WorkGroupID.x);
  uint i = block * SUMA_WG_1D + gl_LocalInvocationIndex;
  uint c = SUMA_OFFLOAD_DEAD;
  uvec4 t0 = uvec4(0u), t1 = uvec4(0u), t2 = uvec4(0u);
  if (i < pc.p.num_items) {
    t2 = texelFetch(src, int(3u * i + 2u));
    uint pose_id = t2.SUMA_META_POSE_ID;
    bool far_pose = pose_id < pc.p.num_poses && sumaTexelUint(far, pose_id) != 0u;
    c = sumaOffloadClass(t2.SUMA_META_FLAGS, t2.SUMA_META_UPDATED, far_pose, pc.p.active_since);
  }
  uint is_moved = c == SUMA_OFFLOAD_MOVE ? 1u : 0u;
  uint before = sumaExclusivePrefix(is_moved);
  if (c == SUMA_OFFLOAD_MOVE) {
    t0 = texelFetch(src, int(3u * i));
    t1 = texelFetch(src, int(3u * i + 1u));
    uint slot = sumaTexelUint(offsets, gl_WorkGroupID.x) + before;
    moved[3u * slot] = t0;
    moved[3u * slot + 1u] = t1;
    moved[3u * slot + 2u] = t2;
    surfel_words[12u * i + 11u] = 0u;  // Surfel::flags: removed
  }
  // The block's bounds from the surfels that stay: this workgroup is the block's only writer.
  if (gl_LocalInvocationIndex == 0u) {
    block_bounds[block] = 0u;
    block_oldest[block] = SUMA_BLOCK_EMPTY;
  }
  memoryBarrierBuffer();
  barrier();
  bool kept = c == SUMA_OFFLOAD_KEEP;
  SUMA_RAISE_BLOCK_BOUND(block_bounds, kept, i, t2.SUMA_META_UPDATED)
  SUMA_LOWER_BLOCK_BOUND(block_oldest, kept, i, t2.SUMA_META_CREATED)
}
