// Spherical projection of a 3D point into the image (paper step 2). The CPU reference
// (modules/preprocess/src/preprocess_cpu.cpp) implements the same formula; see docs/architecture.md.
#ifndef SUMA_SHADERS_PROJECTION_GLSL
#define SUMA_SHADERS_PROJECTION_GLSL

const float SUMA_PI = 3.14159265358979323846;

// Returns false when the point is outside the depth range or the vertical field of view.
bool sumaProject(vec3 p, ImageGeometry g, out uvec2 pixel, out float range_m) {
  range_m = length(p);
  if (!(range_m >= g.min_range_m && range_m <= g.max_range_m)) return false;
  float yaw = atan(p.y, p.x);
  float pitch = asin(clamp(p.z / range_m, -1.0, 1.0));
  float u = 0.5 * (1.0 - yaw / SUMA_PI) * float(g.width);
  float v = (g.fov_up_rad - pitch) / g.fov_rad * float(g.height);
  if (!(v >= 0.0 && v < float(g.height))) return false;
  int iu = clamp(int(floor(u)), 0, int(g.width) - 1);
  int iv = clamp(int(floor(v)), 0, int(g.height) - 1);
  pixel = uvec2(iu, iv);
  return true;
}

// Motion compensation of one point (see ProjectParams): exp(s xi) p to first order in s.
vec3 sumaDeskew(vec3 p, float t, vec4 v, vec4 w) {
  if (v.w == SUMA_DESKEW_OFF) return p;
  float s = (v.w == SUMA_DESKEW_TIMES ? t * w.w : fract(-atan(p.y, p.x) / (2.0 * SUMA_PI))) - 0.5;
  return p + s * (cross(w.xyz, p) + v.xyz);
}

#endif
