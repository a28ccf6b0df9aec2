#version 460
// Paper step 5d: contradicted surfels lose stability; surfels with low stability, and unstable ones
// older than unstable_max_age scans, are removed (flags cleared; compaction reclaims the slots).
// When the map runs full, surfels not updated since evict_before go too (oldest first).
#extension GL_GOOGLE_include_directive : require

#include "suma/shaders/layouts.h"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { UpdateParams p; } pc;

layout(std430, binding = 0) buffer Surfels { Surfel surfels[]; };
layout(std430, binding = 1) readonly buffer Constants { MapConstants k; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.p.num_surfels) return;
  Surfel s = surfels[i];
  if ((s.flags & SUMA_SURFEL_ALIVE) == 0u) return;
  if ((s.flags & SUMA_SURFEL_PENALTY) != 0u) {
    if (s.updated != pc.p.scan) s.normal.w = max(s.normal.w - k.stability_penalty, -k.stability_max);
    s.flags &= ~SUMA_SURFEL_PENALTY;
  }
  bool unstable = s.normal.w < k.stability_stable;
  if (s.normal.w < k.stability_remove || (unstable && pc.p.scan - s.created > pc.p.unstable_max_age) ||
      s.updated < pc.p.evict_before) {
    s.flags = 0u;
  }
  surfels[i].normal.w = s.normal.w;
  surfels[i].flags = s.flags;
}
