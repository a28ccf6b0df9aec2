#version 460
// Paper step 4, the map-based loop check: the composed view is the active (new) map's view with its
// gaps filled from the inactive (old) map's view rendered at the loop hypothesis. Both views share
// one image geometry and view frame; a pixel is valid where its vertex and normal are (w > 0).
#extension GL_GOOGLE_include_directive : require

#include "suma/shaders/layouts.h"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { ComposeParams p; } pc;

layout(std430, binding = 0) readonly buffer ActiveVertices { vec4 active_vertices[]; };
layout(std430, binding = 1) readonly buffer ActiveNormals { vec4 active_normals[]; };
layout(std430, binding = 2) readonly buffer InactiveVertices { vec4 inactive_vertices[]; };
layout(std430, binding = 3) readonly buffer InactiveNormals { vec4 inactive_normals[]; };
layout(std430, binding = 4) writeonly buffer ComposedVertices { vec4 composed_vertices[]; };
layout(std430, binding = 5) writeonly buffer ComposedNormals { vec4 composed_normals[]; };

void main() {
  uint pix = gl_GlobalInvocationID.x;
  if (pix >= pc.p.pixels) return;
  bool from_new = active_vertices[pix].w > 0.0 && active_normals[pix].w > 0.0;
  composed_vertices[pix] = from_new ? active_vertices[pix] : inactive_vertices[pix];
  composed_normals[pix] = from_new ? active_normals[pix] : inactive_normals[pix];
}
