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
struct alignas(16) vec4 {
  float x, y, z, w;
};
struct alignas(16) mat4 {
  float m[16];
}; /* column-major, as GLSL */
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
  float fov_up_rad; /* elevation of the top image edge */
  float fov_rad;    /* fov_up - fov_down, > 0 */
  float min_range_m;
  float max_range_m;
  uint pad0;
  uint pad1;
};

/* Push constants of preprocess/project.comp and vertex_map.comp. Points are vec4 (x, y, z,
 * intensity) in the sensor frame, with a float time per point after the scan's time (a separate
 * buffer). Deskewing (motion compensation within a sweep, decision 113): a point measured f sweeps
 * after the scan's time is moved by exp(s xi) ~ (I + s [w]x, s v), s = f - 1/2, into the frame of
 * the sweep's middle, with xi = (v, w) the sensor's motion over one scan interval (constant
 * velocity). f is the point's time times 1 / interval (SUMA_DESKEW_TIMES), or from its azimuth
 * (SUMA_DESKEW_AZIMUTH): the sweep starts facing forward at the scan's time and turns clockwise seen
 * from above, f = the clockwise angle from forward / 2 pi. */
#define SUMA_DESKEW_OFF 0.0
#define SUMA_DESKEW_AZIMUTH 1.0
#define SUMA_DESKEW_TIMES 2.0
struct ProjectParams {
  vec4 deskew_v; /* translation per scan interval (m), w = SUMA_DESKEW_* mode */
  vec4 deskew_w; /* rotation vector per scan interval (rad), w = 1 / interval (s^-1) */
  vec4 pad_a;
  vec4 pad_b;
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

/* ---- Surfel map (paper step 5) ---------------------------------------------------------- */

/* Surfel flags. */
#define SUMA_SURFEL_ALIVE 1u
#define SUMA_SURFEL_PENALTY 2u /* contradicted by a measurement this scan */

/* One surfel, stored in the frame of the scan that created it (pose_id), so that a pose-graph
 * correction moves it by changing poses[pose_id] only. 48 bytes. */
struct Surfel {
  vec4 position; /* xyz in the creating scan's frame, w = radius (m) */
  vec4 normal;   /* xyz unit normal in the creating scan's frame, w = stability (log-odds) */
  uint pose_id;  /* index into the pose buffer (= index of the creating scan) */
  uint created;  /* scan index of creation */
  uint updated;  /* scan index of the last confirming measurement */
  uint flags;    /* SUMA_SURFEL_* */
};

/* Block bounds: per block of SUMA_WG_1D surfel slots (= one workgroup of the per-surfel passes), an
 * upper bound of `updated` over the block's live surfels; SUMA_BLOCK_UNKNOWN never skips. The
 * passes that set `updated` raise it; compaction and offload rebuild it (docs/decisions.md 33). */
#define SUMA_BLOCK_UNKNOWN 0xFFFFFFFFu
/* Oldest-creation bounds: per block a lower bound of `created` over its live surfels, lowered by
 * creation, rebuilt by compaction and offload; SUMA_BLOCK_EMPTY where no surfel was written since,
 * 0 (unknown) never skips. With the bounds of `updated` they bound each block's lifetimes, which
 * the old map's view of the loop closer culls by (decision 96). */
#define SUMA_BLOCK_EMPTY 0xFFFFFFFFu

/* Per-pixel association result of mapping/associate.comp: a surfel index, or one of these. */
#define SUMA_ASSOC_NONE 0xFFFFFFFFu   /* no valid measurement */
#define SUMA_ASSOC_CREATE 0xFFFFFFFEu /* valid measurement that no surfel explains: create one */
/* In the high word of a bid (distance bits, a positive float: bit 31 free): the bid comes from a
 * neighbouring pixel whose measurement the surfel's disc covers (associate.comp). */
#define SUMA_BID_NEIGHBOUR 0x80000000u

/* Which surfels a render pass draws. */
#define SUMA_RENDER_ACTIVE 0u   /* updated within the active window: tracking, map update */
#define SUMA_RENDER_INACTIVE 1u /* not updated within the window: loop-closure views */
#define SUMA_RENDER_ALL 2u

/* Push constants of mapping/render.comp and mapping/model_resolve.comp. */
struct RenderParams {
  mat4 T_view_world;
  ImageGeometry image;
  uint num_surfels;
  uint mode;           /* SUMA_RENDER_* */
  uint active_since;   /* surfels with updated >= active_since are active */
  uint max_splat_px;   /* half-size cap of a splat window, pixels */
  float min_stability; /* draw only surfels at least this stable (log-odds) */
  uint points_only;    /* 1: each surfel only at its centre's pixel, depth of the centre (index maps) */
  /* Draw only surfels whose lifetime [created, updated] meets [window_lo, window_hi] (the loop
   * closer's old view: the map as it was around the candidate; decision 96). 0, ~0: no window.
   * Workgroup w draws block block_list[w] (BlockList), chosen on the host from the block bounds. */
  uint window_lo;
  uint window_hi;
};

/* Push constants of odometry/icp.comp (one Gauss-Newton linearisation, paper step 3). */
struct IcpParams {
  mat4 T_model_data; /* current estimate: data (sensor) frame -> model view frame */
  ImageGeometry image;
  float max_distance_m; /* reject pairs farther apart */
  float min_normal_cos; /* reject pairs whose normals differ more (cos of the angle) */
  float huber_k;        /* Huber threshold on the point-to-plane residual, m */
  uint pad0;
};

/* Per-workgroup partial sums of the normal equations: 21 (upper triangle of J^T W J, row-major),
 * 6 (J^T W r), then sum of w r^2, inliers, valid data pixels, sum of r^2 (unweighted). */
#define SUMA_ICP_SUMS 32
/* ICP workgroup (1D) and the consecutive pixels each invocation sums before the cross-lane sums. */
#define SUMA_ICP_WG 64
#define SUMA_ICP_PIXELS 32

/* Push constants of the map-update passes (paper step 5). */
struct UpdateParams {
  ImageGeometry image;   /* the view is the current scan's pose: surfels arrive through view poses */
  uint scan;             /* index of the current scan (= its pose id) */
  uint num_surfels;      /* surfels in use before this update */
  uint capacity;         /* surfels the buffer holds */
  uint unstable_max_age; /* unstable surfels older than this (scans) are removed */
  uint evict_before;     /* capacity pressure: surfels not updated since this scan are removed */
  uint skip_below;       /* maintain skips blocks whose bound is below this (and >= evict_before) */
  uint pad1;
  uint pad2;
};

/* Push constants of the prefix-sum helpers (mapping/scan_groups.comp, compaction). */
struct ScanParams {
  uint num_items;  /* items of the per-item passes */
  uint num_groups; /* workgroups of those passes (SUMA_WG_1D items each) */
  uint base;       /* added to every offset (e.g. surfels already in use) */
  uint first;      /* compaction: item i of the passes is slot first + i (0 elsewhere) */
};

/* Push constants of the in-place offload (mapping/offload_count.comp, offload_scatter.comp): of the
 * listed blocks, live surfels whose creating pose is flagged far (far[pose_id] != 0) and that are
 * inactive (updated < active_since) are copied to the moved range and removed from their slots;
 * the others stay where they are (docs/decisions.md 112). */
struct OffloadParams {
  uint num_items;    /* slots in use */
  uint num_groups;   /* workgroups = listed blocks (SUMA_WG_1D slots each) */
  uint active_since; /* surfels updated at or after this scan are active: never offloaded */
  uint num_poses;    /* entries of the far-flag buffer */
};

/* Constants of the map update, in a small storage buffer written once (too many for push constants). */
struct MapConstants {
  float max_distance_m;    /* |n_s . (v - p_s)| below this is compatible (0.2 m) */
  float min_normal_cos;    /* normals within acos of this are compatible (45 deg) */
  float pixel_angle_rad;   /* angular size of a pixel, for measurement radii */
  float p_stable;          /* 0.6 */
  float inv_sigma_angle2;  /* 1 / sigma_a^2 (1/rad^2) */
  float inv_sigma_dist2;   /* 1 / sigma_d^2 (1/m^2) */
  float stability_max;     /* log-odds bound, +-stability_max */
  float stability_stable;  /* at or above: stable */
  float stability_remove;  /* below: removed */
  float stability_penalty; /* subtracted when contradicted */
  float min_radius_m;      /* 0.05 */
  float max_radius_m;      /* 1.0 */
};

/* Push constants of loop/compose.comp: the composed view of a loop-closure check. */
struct ComposeParams {
  uint pixels;
  uint pad0;
  uint pad1;
  uint pad2;
};

#ifdef __cplusplus
} /* namespace suma::shaders::glsl */
#endif

#endif /* SUMA_SHADERS_LAYOUTS_H */
