#pragma once
// C++ view of shaders/include/suma/shaders/layouts.h with the std430 layout checked at compile time.
#include <cstddef>

#include "suma/shaders/layouts.h"

namespace suma::shaders::glsl {

static_assert(sizeof(vec4) == 16 && alignof(vec4) == 16);
static_assert(sizeof(mat4) == 64 && alignof(mat4) == 16);

static_assert(sizeof(ImageGeometry) == 32);
static_assert(offsetof(ImageGeometry, width) == 0);
static_assert(offsetof(ImageGeometry, height) == 4);
static_assert(offsetof(ImageGeometry, fov_up_rad) == 8);
static_assert(offsetof(ImageGeometry, fov_rad) == 12);
static_assert(offsetof(ImageGeometry, min_range_m) == 16);
static_assert(offsetof(ImageGeometry, max_range_m) == 20);

static_assert(sizeof(ProjectParams) == 112);
static_assert(offsetof(ProjectParams, deskew_v) == 0);
static_assert(offsetof(ProjectParams, deskew_w) == 16);
static_assert(offsetof(ProjectParams, image) == 64);
static_assert(offsetof(ProjectParams, num_points) == 96);
static_assert(sizeof(ProjectParams) <= 128, "push constants: 128 bytes is the guaranteed minimum");

static_assert(sizeof(PixelParams) == 32);
static_assert(offsetof(PixelParams, image) == 0);

static_assert(sizeof(Surfel) == 48);
static_assert(offsetof(Surfel, position) == 0);
static_assert(offsetof(Surfel, normal) == 16);
static_assert(offsetof(Surfel, pose_id) == 32);
static_assert(offsetof(Surfel, created) == 36);
static_assert(offsetof(Surfel, updated) == 40);
static_assert(offsetof(Surfel, flags) == 44);

static_assert(sizeof(RenderParams) == 128);
static_assert(offsetof(RenderParams, min_stability) == 112);
static_assert(offsetof(RenderParams, image) == 64);
static_assert(offsetof(RenderParams, num_surfels) == 96);
static_assert(offsetof(RenderParams, max_splat_px) == 108);

static_assert(sizeof(IcpParams) == 112);
static_assert(offsetof(IcpParams, image) == 64);
static_assert(offsetof(IcpParams, max_distance_m) == 96);
static_assert(offsetof(IcpParams, huber_k) == 104);

static_assert(sizeof(UpdateParams) == 64);
static_assert(offsetof(UpdateParams, evict_before) == 48);
static_assert(offsetof(UpdateParams, image) == 0);
static_assert(offsetof(UpdateParams, scan) == 32);
static_assert(offsetof(UpdateParams, unstable_max_age) == 44);

static_assert(sizeof(ScanParams) == 16);
static_assert(sizeof(OffloadParams) == 16);
static_assert(offsetof(OffloadParams, active_since) == 8);
static_assert(sizeof(MapConstants) == 48);
static_assert(offsetof(MapConstants, stability_penalty) == 36);
static_assert(offsetof(MapConstants, max_radius_m) == 44);
static_assert(sizeof(ComposeParams) == 16);

}  // namespace suma::shaders::glsl
