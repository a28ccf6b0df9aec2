#pragma once
// suma bench render: the surfel renders of paper steps 3a and 5a on the map of a real drive (see
// bench_render.cpp).
#include "args.hpp"

namespace suma::cli {

int benchRender(const Args& args);

}  // namespace suma::cli
