#version 460
// Paper step 5e, compaction part 2: copy the live surfels of slots [first, first + num_items) to
// their new slots from first on, keeping their order (slots below first are not touched).
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"
#include "suma/shaders/block_bounds.glsl"
#include "suma/shaders/prefix.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { ScanParams p; } pc;

// Inputs as texels (texels.glsl).
layout(binding = 0) uniform usamplerBuffer src;  // Surfel[]
layout(binding = 1) uniform usamplerBuffer offsets;
// Surfel[], three uvec4 each (texels.glsl)
layout(std430, binding = 2) writeonly buffer Dst { uvec4 dst[]; };
layout(std430, binding = 3) buffer BlockBounds { uint block_bounds[]; };  // of dst, cleared to 0
layout(std430, binding = 4) buffer BlockOldest { uint block_oldest[]; };  // of dst, cleared to EMPTY

void main() {
  uint i = gl_GlobalInvocationID.x;
  uint from = pc.p.first + i;  // slot read; slots are written from `base` (= first) on
  // Copied as its three raw texels: three stores instead of one per field (each store is a loop
  // over the lanes on lavapipe).
  uvec4 t0 = uvec4(0u), t1 = uvec4(0u), t2 = uvec4(0u);
  if (i < pc.p.num_items) {
    t0 = texelFetch(src, int(3u * from));
    t1 = texelFetch(src, int(3u * from + 1u));
    t2 = texelFetch(src, int(3u * from + 2u));
  }
  bool alive = i < pc.p.num_items && (t2.SUMA_META_FLAGS & SUMA_SURFEL_ALIVE) != 0u;
  uint slot = sumaTexelUint(offsets, gl_WorkGroupID.x) + sumaExclusivePrefix(alive ? 1u : 0u);
  if (alive) {
    dst[3u * slot] = t0;
    dst[3u * slot + 1u] = t1;
    dst[3u * slot + 2u] = t2;
  }
  SUMA_RAISE_BLOCK_BOUND(block_bounds, alive, slot, t2.SUMA_META_UPDATED)
  SUMA_LOWER_BLOCK_BOUND(block_oldest, alive, slot, t2.SUMA_META_CREATED)
}
