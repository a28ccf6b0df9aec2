/* Buffer and push-constant layouts shared by GLSL compute shaders and C++ (std430 / push constants).
 *
 * This file is included by both languages: GLSL through `#include "suma/shaders/layouts.h"`
 * (GL_GOOGLE_include_directive), C++ through suma/shaders/layouts.hpp, which adds static_asserts on
 * every size and offset. Rules: only 4-byte scalars, vec4 and mat4 (no vec3 in std430 buffers);
 * pad structs to 16 bytes by hand.
 */
#ifndef SUMA_SHADERS_LAYOUTS_H
#define SUMA_SHADERS_LAYOUTS_H

#ifdef __cplusplus
#include <cstdint>
namespace suma::shaders::glsl {
using uint = std::uint32_t;
struct alignas(16) vec4 { float x, y, z, w; };
struct alignas(16) mat4 { float m[16]; }; /* column-major, as GLSL */
#endif

/* Workgroup sizes. */
#define SUMA_WG_1D 256
#define SUMA_WG_2D_X 16
#define SUMA_WG_2D_Y 8

/* Sentinel of the index map: no point / no surfel in this pixel. */
#define SUMA_INVALID_INDEX 0xFFFFFFFFu

/* Spherical image geometry (paper step 2). Row 0 is the top (fov_up); column 0 looks backwards
 * (yaw = +pi) and columns advance clockwise seen from above, as in the original SuMa. */
struct ImageGeometry {
  uint width;
  uint height;
  float fov_up_rad;   /* elevation of the top image edge */
  float fov_rad;      /* fov_up - fov_down, > 0 */
  float min_range_m;
  float max_range_m;
  uint pad0;
  uint pad1;
};

/* Push constants of preprocess/project.comp. Points are vec4 (x, y, z, intensity) in the sensor
 * frame; T_view_sensor moves them into the view frame before projection (identity for step 2). */
struct ProjectParams {
  mat4 T_view_sensor;
  ImageGeometry image;
  uint num_points;
  uint pad0;
  uint pad1;
  uint pad2;
};

/* Push constants of the per-pixel preprocess passes. */
struct PixelParams {
  ImageGeometry image;
};

#ifdef __cplusplus
} /* namespace suma::shaders::glsl */
#endif

#endif /* SUMA_SHADERS_LAYOUTS_H */
