#version 460
// Paper step 3a: the winning surfel of each pixel into the model vertex, normal and index maps (view
// frame). The vertex is where the pixel's ray meets the surfel's disc, at the depth the render pass
// tested, so model points do not carry the pixel quantisation.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"

layout(local_size_x = SUMA_WG_2D_X, local_size_y = SUMA_WG_2D_Y) in;
layout(push_constant) uniform Push { RenderParams p; } pc;

layout(binding = 0) uniform usamplerBuffer surfels;     // Surfel[] as texels (texels.glsl)
layout(binding = 1) uniform usamplerBuffer view_poses;  // mat4 T_view_scan[] as texels
layout(binding = 2) uniform usamplerBuffer keys;        // uint64_t[] as texels
layout(std430, binding = 3) writeonly buffer Vertices { vec4 vertices[]; };
layout(std430, binding = 4) writeonly buffer Normals { vec4 normals[]; };
layout(std430, binding = 5) writeonly buffer Indices { uint indices[]; };
layout(binding = 6) uniform usamplerBuffer rays;  // vec4[] as texels

void main() {
  uvec2 px = gl_GlobalInvocationID.xy;
  ImageGeometry g = pc.p.image;
  if (px.x >= g.width || px.y >= g.height) return;
  uint pix = px.y * g.width + px.x;
  uvec2 key = sumaTexelU64Words(keys, pix);  // (low: surfel index, high: depth bits)
  if (key == uvec2(0xFFFFFFFFu)) {
    vertices[pix] = vec4(0.0);
    normals[pix] = vec4(0.0);
    indices[pix] = SUMA_INVALID_INDEX;
    return;
  }
  uint i = key.x;
  mat4 T = sumaTexelMat4(view_poses, sumaSurfelMeta(surfels, i).SUMA_META_POSE_ID);
  vec3 n = mat3(T) * sumaSurfelNormal(surfels, i).xyz;
  float t = uintBitsToFloat(key.y);
  vec3 x = t * sumaTexelVec4(rays, pix).xyz;
  // The index map (points_only): the centre itself, and the disc's radius in the normal's w, which
  // the update's association reads instead of the surfel and its pose.
  float w = 1.0;
  if (pc.p.points_only != 0u) {
    vec4 position = sumaSurfelPosition(surfels, i);
    x = (T * vec4(position.xyz, 1.0)).xyz;
    w = position.w;
  }
  vertices[pix] = vec4(x, t);
  normals[pix] = vec4(n, w);
  indices[pix] = i;
}
