#pragma once
// The CLI's statistics are eval's (suma/eval/statistics.hpp: linear interpolation, NaN for no values).
#include "suma/eval/statistics.hpp"

namespace suma::cli {
using eval::quantile;
}  // namespace suma::cli
