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
  // The totals of the subgroups before this one: each lane adds `per` consecutive totals, then one
  // subgroup sum. On lavapipe a shared-memory load is a loop over the lanes, so this is `per`
  // (4 for 8-wide subgroups) of them per invocation instead of up to 31 in a row.
  uint per = (gl_NumSubgroups + gl_SubgroupSize - 1u) / gl_SubgroupSize;
  uint partial = 0u;
  for (uint k = 0u; k < per; ++k) {
    uint s = gl_SubgroupInvocationID * per + k;
    if (s < gl_SubgroupID) partial += suma_subgroup_totals[s];
  }
  return subgroupAdd(partial) + inclusive - value;
}

#endif
