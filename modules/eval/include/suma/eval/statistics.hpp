#pragma once
// Order statistics of samples (errors, timings): the project's one quantile.
#include <utility>
#include <vector>

namespace suma::eval {

/// The q-quantile, q in [0, 1], of finite `values`: the sorted values interpolated linearly at
/// position q (n - 1), as (1 - t) v[i] + t v[i + 1] (numpy's default "linear" method, Hyndman and
/// Fan's type 7). q = 0 is the minimum, 1 the maximum, 0.5 the median: the mean of the two middle
/// values for an even count, as numpy.median. NaN for no values; throws suma::Error for q outside [0, 1].
double quantile(std::vector<double> values, double q);

/// quantile(values, 0.5).
inline double median(std::vector<double> values) { return quantile(std::move(values), 0.5); }

}  // namespace suma::eval
