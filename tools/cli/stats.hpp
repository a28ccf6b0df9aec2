#pragma once
#include <vector>

namespace suma::cli {
/// The q-quantile (0..1) of `v` by linear interpolation; 0 for an empty vector.
double quantile(std::vector<double> v, double q);
}  // namespace suma::cli
