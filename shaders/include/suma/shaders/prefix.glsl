// Workgroup-local exclusive prefix sum over SUMA_WG_1D values: subgroup scans, then the subgroup
// totals in one shared array and a single barrier (barriers are what costs on lavapipe). Integer
// sums are exact, so the order of additions does not matter: deterministic. Call from every
// invocation. The including shader enables GL_KHR_shader_subgroup_basic and _arithmetic.
#ifndef SUMA_SHADERS_PREFIX_GLSL
#define SUMA_SHADERS_PREFIX_GLSL

shared uint suma_subgroup_totals[SUMA_WG_1D];

uint sumaExclusivePrefix(uint value) {
  uint inclusive = subgroupInclusiveAdd(value);
  if (gl_SubgroupInvocationID == gl_SubgroupSize - 1u) suma_subgroup_totals[gl_SubgroupID] = inclusive;
  barrier();
  uint before = 0u;
  for (uint s = 0u; s < gl_SubgroupID; ++s) before += suma_subgroup_totals[s];
  return before + inclusive - value;
}

#endif
