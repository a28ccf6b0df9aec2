// Workgroup-local exclusive prefix sum over SUMA_WG_1D flags (Hillis-Steele in shared memory): the
// deterministic ordering behind surfel creation and compaction. Call from every invocation.
#ifndef SUMA_SHADERS_PREFIX_GLSL
#define SUMA_SHADERS_PREFIX_GLSL

shared uint suma_prefix[2][SUMA_WG_1D];

uint sumaExclusivePrefix(uint value) {
  uint lid = gl_LocalInvocationIndex;
  uint src = 0u;
  suma_prefix[0][lid] = value;
  barrier();
  for (uint offset = 1u; offset < SUMA_WG_1D; offset *= 2u) {
    uint x = suma_prefix[src][lid];
    if (lid >= offset) x += suma_prefix[src][lid - offset];
    suma_prefix[1u - src][lid] = x;
    barrier();
    src = 1u - src;
  }
  return suma_prefix[src][lid] - value;
}

#endif
