#version 460
// Paper steps 3a and 5a (and 4b): splat the surfels (active, inactive or all) at a view pose into a
// depth/index key image. Each surfel is a disc: every pixel around its centre (at most max_splat_px
// away) whose ray meets the disc gets the depth of that intersection; the nearest disc wins a pixel
// via 64-bit atomicMin(depth bits << 32 | surfel index). Rays come from the view's ray table. With
// points_only (the index map of the map update), a surfel covers only the pixel of its centre.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/projection.glsl"
#include "suma/shaders/texels.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { RenderParams p; } pc;

layout(binding = 0) uniform usamplerBuffer surfels;     // Surfel[] as texels (texels.glsl)
layout(binding = 1) uniform usamplerBuffer view_poses;  // mat4 T_view_scan[] as texels
layout(std430, binding = 2) buffer Keys { uint64_t keys[]; };  // cleared to ~0 before this pass
layout(binding = 3) uniform usamplerBuffer rays;        // unit ray per pixel (vec4[])
layout(binding = 4) uniform usamplerBuffer block_list;    // uint[] as texels: the blocks drawn
layout(binding = 5) uniform usamplerBuffer key_texels;    // binding 2 again, read as texels

// Reads only the fields it tests: most surfels of a long drive are not drawn (inactive ones in the
// tracking view, active ones in the loop view), and on lavapipe every loaded word costs.
bool drawn(uvec4 meta, float stability) {
  if ((meta.SUMA_META_FLAGS & SUMA_SURFEL_ALIVE) == 0u) return false;
  if (meta.SUMA_META_UPDATED < pc.p.window_lo || meta.SUMA_META_CREATED > pc.p.window_hi) return false;
  if (pc.p.mode != SUMA_RENDER_ALL) {
    bool recent = meta.SUMA_META_UPDATED >= pc.p.active_since;
    if ((pc.p.mode == SUMA_RENDER_ACTIVE) != recent) return false;
  }
  return stability >= pc.p.min_stability;
}

// atomicMin only where the key wins against what the pixel holds: keys only decrease, so a value
// read at or below `key` (even a stale one) means the atomic would change nothing. The result is
// the same; most discs of a long drive's map lie behind a nearer one, and on lavapipe each atomic
// is a scalar compare-and-swap loop over the lanes while a texel fetch is one vector gather.
// `held`: the pixel's key as read (sumaTexelU64Words(key_texels, pix)).
void drawKey(uint pix, uint64_t key, uvec2 held) {
  if (key < packUint2x32(held)) atomicMin(keys[pix], key);
}

void main() {
  // Only the blocks whose bounds show a surfel this view may draw (the host's list, BlockList): an
  // active view skips the old blocks of a long drive's map, the loop closer's old view the recent
  // ones and those outside its window.
  uint block = sumaTexelUint(block_list, gl_WorkGroupID.x);
  uint i = block * SUMA_WG_1D + gl_LocalInvocationID.x;
  if (i >= pc.p.num_surfels) return;
  uvec4 meta = sumaSurfelMeta(surfels, i);
  vec4 normal = sumaSurfelNormal(surfels, i);  // w: stability
  if (!drawn(meta, normal.w)) return;
  vec4 position = sumaSurfelPosition(surfels, i);  // w: radius
  mat4 T = sumaTexelMat4(view_poses, meta.SUMA_META_POSE_ID);
  vec3 c = (T * vec4(position.xyz, 1.0)).xyz;
  vec3 n = mat3(T) * normal.xyz;
  if (dot(n, c) >= 0.0) return;  // seen from behind
  uvec2 px;
  float range_m;
  if (!sumaProject(c, pc.p.image, px, range_m)) return;
  ImageGeometry g = pc.p.image;
  if (pc.p.points_only != 0u) {
    uint pix = px.y * g.width + px.x;
    uint64_t key = (uint64_t(floatBitsToUint(range_m)) << 32) | uint64_t(i);
    drawKey(pix, key, sumaTexelU64Words(key_texels, pix));
    return;
  }
  float radius = position.w;
  float angle = radius / range_m;
  int hx = min(int(ceil(angle * float(g.width) / 6.28318531)), int(pc.p.max_splat_px));
  int hy = min(int(ceil(angle * float(g.height) / g.fov_rad)), int(pc.p.max_splat_px));
  float nc = dot(n, c);
  // Every point of the disc is at least range_m - radius from the view; a pixel that already holds
  // a nearer depth cannot take this disc, so its ray is not intersected. The bound is lowered by a
  // margin far above the rounding of t, so that no pixel the disc would win is skipped (same keys).
  uint nearest_bits = floatBitsToUint(max((range_m - radius) * 0.999 - 1e-3, 0.0));
  for (int dy = -hy; dy <= hy; ++dy) {
    int v = int(px.y) + dy;
    if (v < 0 || v >= int(g.height)) continue;
    for (int dx = -hx; dx <= hx; ++dx) {
      uint pix = uint(v) * g.width + uint((int(px.x) + dx + int(g.width)) % int(g.width));
      uvec2 held = sumaTexelU64Words(key_texels, pix);
      if (held.y < nearest_bits) continue;  // held.y: the depth bits (high word)
      vec3 d = sumaTexelVec4(rays, pix).xyz;
      float denom = dot(n, d);
      if (denom > -1e-3) continue;  // parallel to the disc, or its back side
      float t = nc / denom;
      if (t <= 0.0 || distance(t * d, c) > radius) continue;
      drawKey(pix, (uint64_t(floatBitsToUint(t)) << 32) | uint64_t(i), held);
    }
  }
}
