// Raising block bounds (layouts.h, docs/decisions.md 33) from a scatter of consecutive slots: one
// atomicMax per subgroup when its active lanes write into one block (the usual case), else one per
// lane. An atomic is a loop over the lanes on lavapipe. Max is order-free: the bounds are the same
// bits as with one atomic per lane. Call from uniform control flow (every lane of the subgroup);
// needs GL_KHR_shader_subgroup_basic and _arithmetic.
#ifndef SUMA_SHADERS_BLOCK_BOUNDS_GLSL
#define SUMA_SHADERS_BLOCK_BOUNDS_GLSL

#define SUMA_RAISE_BLOCK_BOUND(bounds, active, slot, value)                          \
  {                                                                                  \
    uint suma_block = (active) ? (slot) / SUMA_WG_1D : 0xFFFFFFFFu;                  \
    uint suma_lo = subgroupMin(suma_block);                                          \
    uint suma_hi = subgroupMax((active) ? suma_block : 0u);                          \
    uint suma_max = subgroupMax((active) ? (value) : 0u);                            \
    if (suma_lo == suma_hi) {                                                        \
      if (subgroupElect()) atomicMax(bounds[suma_lo], suma_max);                     \
    } else if (active) {                                                             \
      atomicMax(bounds[suma_block], (value));                                        \
    }                                                                                \
  }

// The same for the oldest-creation bounds (layouts.h): one atomicMin per subgroup where it can.
#define SUMA_LOWER_BLOCK_BOUND(bounds, active, slot, value)                          \
  {                                                                                  \
    uint suma_block = (active) ? (slot) / SUMA_WG_1D : 0xFFFFFFFFu;                  \
    uint suma_lo = subgroupMin(suma_block);                                          \
    uint suma_hi = subgroupMax((active) ? suma_block : 0u);                          \
    uint suma_min = subgroupMin((active) ? (value) : 0xFFFFFFFFu);                   \
    if (suma_lo == suma_hi) {                                                        \
      if (subgroupElect()) atomicMin(bounds[suma_lo], suma_min);                     \
    } else if (active) {                                                             \
      atomicMin(bounds[suma_block], (value));                                        \
    }                                                                                \
  }

#endif
