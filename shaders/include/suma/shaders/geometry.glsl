// Small geometry helpers shared by the mapping and odometry shaders.
#ifndef SUMA_SHADERS_GEOMETRY_GLSL
#define SUMA_SHADERS_GEOMETRY_GLSL

// Inverse of a rigid transform [R t; 0 1].
mat4 sumaRigidInverse(mat4 T) {
  mat3 Rt = transpose(mat3(T));
  vec3 t = -(Rt * T[3].xyz);
  return mat4(vec4(Rt[0], 0.0), vec4(Rt[1], 0.0), vec4(Rt[2], 0.0), vec4(t, 1.0));
}

// Paper step 5: radius of a measurement at range d with normal n (view frame), clamped.
float sumaMeasurementRadius(vec3 v, vec3 n, float pixel_angle, float r_min, float r_max) {
  float d = length(v);
  float c = clamp(-dot(v / d, n), 0.5, 1.0);
  return clamp(1.41421356 * d * pixel_angle / c, r_min, r_max);
}

#endif
