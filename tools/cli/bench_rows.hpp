#pragma once
// One row of a `suma bench` table: a name, the median, p5 and p95 of its times in ms, and a last
// column of the caller's (the maximum, the slots a render covered).
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "suma/eval/statistics.hpp"

namespace suma::cli {

inline void printQuantileRow(const std::string& name, const std::vector<double>& ms,
                             const std::string& last) {
  std::cout << "  " << std::left << std::setw(12) << name << std::right << std::fixed << std::setprecision(3)
            << " median " << std::setw(8) << eval::quantile(ms, 0.5) << " ms   p5 " << std::setw(8)
            << eval::quantile(ms, 0.05) << "   p95 " << std::setw(8) << eval::quantile(ms, 0.95) << "   "
            << last << "\n";
}

}  // namespace suma::cli
