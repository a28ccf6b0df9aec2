#pragma once
// suma bench graph: the pose-graph optimiser on a synthetic 10 km drive (see bench_graph.cpp).
#include "args.hpp"

namespace suma::cli {

int benchGraph(const Args& args);

}  // namespace suma::cli
