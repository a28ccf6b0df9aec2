#version 460
// Compaction, part 2: copy live surfels to their new slots, keeping their order.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"
#include "suma/shaders/prefix.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { ScanParams p; } pc;

// Inputs as texels (texels.glsl).
layout(binding = 0) uniform usamplerBuffer src;  // Surfel[]
layout(binding = 1) uniform usamplerBuffer offsets;
layout(std430, binding = 2) writeonly buffer Dst { Surfel dst[]; };
layout(std430, binding = 3) buffer BlockBounds { uint block_bounds[]; };  // of dst, cleared to 0

void main() {
  uint i = gl_GlobalInvocationID.x;
  Surfel s;
  if (i < pc.p.num_items) s = sumaSurfel(src, i);
  bool alive = i < pc.p.num_items && (s.flags & SUMA_SURFEL_ALIVE) != 0u;
  uint slot = sumaTexelUint(offsets, gl_WorkGroupID.x) + sumaExclusivePrefix(alive ? 1u : 0u);
  if (alive) {
    dst[slot] = s;
    atomicMax(block_bounds[slot / SUMA_WG_1D], s.updated);
  }
}
