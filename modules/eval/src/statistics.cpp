#include "suma/eval/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "suma/core/errors.hpp"

namespace suma::eval {

double quantile(std::vector<double> v, double q) {
  if (!(q >= 0.0 && q <= 1.0)) throw Error("quantile: q = " + std::to_string(q) + " is not in [0, 1]");
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const double t = pos - static_cast<double>(i);
  if (t == 0.0) return v[i];
  return (1.0 - t) * v[i] + t * v[i + 1];
}

}  // namespace suma::eval
