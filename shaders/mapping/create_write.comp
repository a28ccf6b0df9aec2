#version 460
// Paper step 5e, part 2: write the new surfels in pixel order (offsets from scan_groups.comp), in
// the frame of the current scan (pose_id = scan), up to the capacity.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"
#include "suma/shaders/block_bounds.glsl"
#include "suma/shaders/geometry.glsl"
#include "suma/shaders/prefix.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { UpdateParams p; } pc;

// Read-only inputs as texels (texels.glsl).
layout(binding = 0) uniform usamplerBuffer assoc;
layout(binding = 1) uniform usamplerBuffer offsets;
layout(binding = 2) uniform usamplerBuffer data_vertices;
layout(binding = 3) uniform usamplerBuffer data_normals;
layout(std430, binding = 4) writeonly buffer Surfels { uvec4 surfels[]; };  // Surfel[], three uvec4 each
layout(binding = 5) uniform usamplerBuffer constants;  // MapConstants
layout(std430, binding = 6) buffer BlockBounds { uint block_bounds[]; };
layout(std430, binding = 7) buffer BlockOldest { uint block_oldest[]; };

void main() {
  uint pix = gl_GlobalInvocationID.x;
  bool create = pix < pc.p.image.width * pc.p.image.height && sumaTexelUint(assoc, pix) == SUMA_ASSOC_CREATE;
  uint slot = sumaTexelUint(offsets, gl_WorkGroupID.x) + sumaExclusivePrefix(create ? 1u : 0u);
  bool write = create && slot < pc.p.capacity;
  SUMA_RAISE_BLOCK_BOUND(block_bounds, write, slot, pc.p.scan)
  SUMA_LOWER_BLOCK_BOUND(block_oldest, write, slot, pc.p.scan)
  if (!write) return;
  MapConstants k = sumaMapConstants(constants);
  vec3 v = sumaTexelVec4(data_vertices, pix).xyz;
  vec3 n = sumaTexelVec4(data_normals, pix).xyz;
  // Position, normal, (pose_id, created, updated, flags): three stores (layouts.h Surfel).
  vec4 position = vec4(v, sumaMeasurementRadius(v, n, k.pixel_angle_rad, k.min_radius_m, k.max_radius_m));
  vec4 normal = vec4(n, log(k.p_stable / (1.0 - k.p_stable)));
  surfels[3u * slot] = floatBitsToUint(position);
  surfels[3u * slot + 1u] = floatBitsToUint(normal);
  surfels[3u * slot + 2u] = uvec4(pc.p.scan, pc.p.scan, pc.p.scan, SUMA_SURFEL_ALIVE);
}
