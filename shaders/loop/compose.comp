#version 460
// Paper step 4, the map-based loop check: the composed view is the active (new) map's view with its
// gaps filled from the inactive (old) map's view rendered at the loop hypothesis. Both views share
// one image geometry and view frame; a pixel is valid where its vertex and normal are (w > 0).
#extension GL_GOOGLE_include_directive : require

#include "suma/shaders/layouts.h"
#include "suma/shaders/texels.glsl"

layout(local_size_x = SUMA_WG_1D) in;
layout(push_constant) uniform Push { ComposeParams p; } pc;

// vec4 images read as texels (texels.glsl).
layout(binding = 0) uniform usamplerBuffer active_vertices;
layout(binding = 1) uniform usamplerBuffer active_normals;
layout(binding = 2) uniform usamplerBuffer inactive_vertices;
layout(binding = 3) uniform usamplerBuffer inactive_normals;
layout(std430, binding = 4) writeonly buffer ComposedVertices { vec4 composed_vertices[]; };
layout(std430, binding = 5) writeonly buffer ComposedNormals { vec4 composed_normals[]; };

void main() {
  uint pix = gl_GlobalInvocationID.x;
  if (pix >= pc.p.pixels) return;
  vec4 av = sumaTexelVec4(active_vertices, pix), an = sumaTexelVec4(active_normals, pix);
  bool from_new = av.w > 0.0 && an.w > 0.0;
  composed_vertices[pix] = from_new ? av : sumaTexelVec4(inactive_vertices, pix);
  composed_normals[pix] = from_new ? an : sumaTexelVec4(inactive_normals, pix);
}
