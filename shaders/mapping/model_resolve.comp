#version 460
// Paper step 3: the winning surfel of each pixel into the model vertex, normal and index maps (view
// frame). The vertex is where the pixel's ray meets the surfel's disc, at the depth the render pass
// tested, so model points do not carry the pixel quantisation.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#include "suma/shaders/layouts.h"

layout(local_size_x = SUMA_WG_2D_X, local_size_y = SUMA_WG_2D_Y) in;
layout(push_constant) uniform Push { RenderParams p; } pc;

layout(std430, binding = 0) readonly buffer Surfels { Surfel surfels[]; };
layout(std430, binding = 1) readonly buffer ViewPoses { mat4 view_poses[]; };  // T_view_scan
layout(std430, binding = 2) readonly buffer Keys { uint64_t keys[]; };
layout(std430, binding = 3) writeonly buffer Vertices { vec4 vertices[]; };
layout(std430, binding = 4) writeonly buffer Normals { vec4 normals[]; };
layout(std430, binding = 5) writeonly buffer Indices { uint indices[]; };
layout(std430, binding = 6) readonly buffer Rays { vec4 rays[]; };

void main() {
  uvec2 px = gl_GlobalInvocationID.xy;
  ImageGeometry g = pc.p.image;
  if (px.x >= g.width || px.y >= g.height) return;
  uint pix = px.y * g.width + px.x;
  uint64_t key = keys[pix];
  if (key == ~uint64_t(0)) {
    vertices[pix] = vec4(0.0);
    normals[pix] = vec4(0.0);
    indices[pix] = SUMA_INVALID_INDEX;
    return;
  }
  uint i = uint(key & 0xFFFFFFFFul);
  Surfel s = surfels[i];
  mat4 T = view_poses[s.pose_id];
  vec3 n = mat3(T) * s.normal.xyz;
  float t = uintBitsToFloat(uint(key >> 32));
  vec3 x = t * rays[pix].xyz;
  if (pc.p.points_only != 0u) x = (T * vec4(s.position.xyz, 1.0)).xyz;  // the centre itself
  vertices[pix] = vec4(x, t);
  normals[pix] = vec4(n, 1.0);
  indices[pix] = i;
}
