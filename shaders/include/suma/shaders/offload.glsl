// Offload classification of one surfel slot (mapping/offload_count.comp, offload_scatter.comp;
// CPU twin: offloadCpu in modules/mapping/src/mapping_cpu.cpp).
#ifndef SUMA_SHADERS_OFFLOAD_GLSL
#define SUMA_SHADERS_OFFLOAD_GLSL

#define SUMA_OFFLOAD_DEAD 0u /* removed: slot reclaimed */
#define SUMA_OFFLOAD_KEEP 1u /* stays on the GPU */
#define SUMA_OFFLOAD_MOVE 2u /* goes to the host store */

uint sumaOffloadClass(uint flags, uint updated, bool far_pose, uint active_since) {
  if ((flags & SUMA_SURFEL_ALIVE) == 0u) return SUMA_OFFLOAD_DEAD;
  return (far_pose && updated < active_since) ? SUMA_OFFLOAD_MOVE : SUMA_OFFLOAD_KEEP;
}

#endif
