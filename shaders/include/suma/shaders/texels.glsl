// Reads through uniform texel buffers: every buffer has an RGBA32UI view (16-byte texels,
// gpu::Buffer::texelView), and a pipeline binds a read-only input that way when its bit is set in
// texel_bindings. On lavapipe a storage-buffer load at a per-invocation address is a scalar loop
// over the SIMD lanes; texelFetch is one vector gather, about 15x cheaper per loaded word
// (docs/decisions.md 36). The bits read are the bits stored: results are unchanged.
#ifndef SUMA_SHADERS_TEXELS_GLSL
#define SUMA_SHADERS_TEXELS_GLSL

// A vec4 array element (vertex maps, normal maps, rays).
vec4 sumaTexelVec4(usamplerBuffer t, uint i) { return uintBitsToFloat(texelFetch(t, int(i))); }

// A Surfel (layouts.h, 48 bytes) is three texels: position, normal, then
// (pose_id, created, updated, flags).
vec4 sumaSurfelPosition(usamplerBuffer t, uint i) { return uintBitsToFloat(texelFetch(t, int(3u * i))); }
vec4 sumaSurfelNormal(usamplerBuffer t, uint i) { return uintBitsToFloat(texelFetch(t, int(3u * i + 1u))); }
uvec4 sumaSurfelMeta(usamplerBuffer t, uint i) { return texelFetch(t, int(3u * i + 2u)); }
#define SUMA_META_POSE_ID x
#define SUMA_META_CREATED y
#define SUMA_META_UPDATED z
#define SUMA_META_FLAGS w

// A mat4 array element (column-major, four texels).
mat4 sumaTexelMat4(usamplerBuffer t, uint i) {
  int b = int(4u * i);
  return mat4(uintBitsToFloat(texelFetch(t, b)), uintBitsToFloat(texelFetch(t, b + 1)),
              uintBitsToFloat(texelFetch(t, b + 2)), uintBitsToFloat(texelFetch(t, b + 3)));
}

// A uint array element (index maps, flags): four per texel.
uint sumaTexelUint(usamplerBuffer t, uint i) { return texelFetch(t, int(i >> 2))[i & 3u]; }

// A uint64_t array element (render keys): two per texel, low word first.
uvec2 sumaTexelU64Words(usamplerBuffer t, uint i) {
  uvec4 v = texelFetch(t, int(i >> 1));
  return (i & 1u) == 0u ? v.xy : v.zw;
}

#ifdef SUMA_SHADERS_LAYOUTS_H
// MapConstants (layouts.h: twelve floats) from its buffer read as three texels.
MapConstants sumaMapConstants(usamplerBuffer t) {
  vec4 a = sumaTexelVec4(t, 0u), b = sumaTexelVec4(t, 1u), c = sumaTexelVec4(t, 2u);
  MapConstants k;
  k.max_distance_m = a.x;
  k.min_normal_cos = a.y;
  k.pixel_angle_rad = a.z;
  k.p_stable = a.w;
  k.inv_sigma_angle2 = b.x;
  k.inv_sigma_dist2 = b.y;
  k.stability_max = b.z;
  k.stability_stable = b.w;
  k.stability_remove = c.x;
  k.stability_penalty = c.y;
  k.min_radius_m = c.z;
  k.max_radius_m = c.w;
  return k;
}
#endif

#endif
