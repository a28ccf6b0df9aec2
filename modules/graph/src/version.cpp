#include <cholmod.h>

#include "suma/graph/version.hpp"

std::string suma::graph::cholmodVersion() {
  int v[3] = {0, 0, 0};
  cholmod_version(v);
  return std::to_string(v[0]) + "." + std::to_string(v[1]) + "." + std::to_string(v[2]);
}
