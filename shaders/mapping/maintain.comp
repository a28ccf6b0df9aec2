#version 460
// Paper step 5d: contradicted surfels lose stability; surfels with low stability, and unstable ones
// older than unstable_max_age scans, are removed (flags cleared; compaction reclaims the slots).
// When the map runs full, surfels not updated since evict_before go too (oldest first).
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { UpdateParams p; } pc;

// Binding 3 is the surfel buffer of binding 0 again, read as texels (texels.glsl): each surfel is
// read and written by its own invocation only.
layout(std430, binding = 0) writeonly buffer Surfels { Surfel surfels[]; };
layout(binding = 1) uniform usamplerBuffer constants;  // MapConstants
layout(binding = 2) uniform usamplerBuffer block_list;  // uint[] as texels: the blocks maintained
layout(binding = 3) uniform usamplerBuffer surfel_texels;
// The lowest slot removed since the last compaction (atomicMin; the compaction starts at its block
// and keeps every slot below: MapUpdater, docs/decisions.md 55).
layout(std430, binding = 4) buffer FirstDead { uint first_dead; };

// Reads and writes only the fields involved (most surfels change nothing on a scan; on lavapipe
// every loaded or stored field costs). Returns whether it removed surfel i.
bool maintain(uint i) {
  if (i >= pc.p.num_surfels) return false;
  uvec4 meta = sumaSurfelMeta(surfel_texels, i);
  uint flags = meta.SUMA_META_FLAGS;
  if ((flags & SUMA_SURFEL_ALIVE) == 0u) return false;
  MapConstants k = sumaMapConstants(constants);
  float stability = sumaSurfelNormal(surfel_texels, i).w;
  uint updated = meta.SUMA_META_UPDATED;
  bool changed = false;
  if ((flags & SUMA_SURFEL_PENALTY) != 0u) {
    if (updated != pc.p.scan) stability = max(stability - k.stability_penalty, -k.stability_max);
    flags &= ~SUMA_SURFEL_PENALTY;
    changed = true;
  }
  bool unstable = stability < k.stability_stable;
  if (stability < k.stability_remove ||
      (unstable && pc.p.scan - meta.SUMA_META_CREATED > pc.p.unstable_max_age) ||
      updated < pc.p.evict_before) {
    flags = 0u;
    changed = true;
  }
  if (!changed) return false;
  surfels[i].normal.w = stability;
  surfels[i].flags = flags;
  return flags == 0u;
}

void main() {
  // Only the blocks of the host's list (BlockList) are dispatched: a block of surfels all updated
  // before skip_below (inactive, and too old for the unstable-age rule) and not before evict_before
  // has nothing that can change (only active surfels are drawn in the index map: penalties,
  // stability). MapUpdater::maintainSkipBelow().
  uint i = sumaTexelUint(block_list, gl_WorkGroupID.x) * SUMA_WG_1D + gl_LocalInvocationID.x;
  bool removed = maintain(i);
  // One atomic per subgroup (an atomic is a loop over the lanes on lavapipe).
  uint lowest = subgroupMin(removed ? i : 0xFFFFFFFFu);
  if (lowest != 0xFFFFFFFFu && subgroupElect()) atomicMin(first_dead, lowest);
}
