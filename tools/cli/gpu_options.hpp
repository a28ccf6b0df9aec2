#pragma once
#include "args.hpp"
#include "suma/gpu/context.hpp"

namespace suma::cli {
/// --device / --validation over the environment defaults.
inline gpu::ContextOptions gpuOptions(const Args& args) {
  gpu::ContextOptions o = gpu::ContextOptions::fromEnvironment();
  o.device = args.value("--device", o.device);
  o.validation = o.validation || args.flag("--validation");
  return o;
}
}  // namespace suma::cli
