#include "suma/loop/candidate_search.hpp"

#include <algorithm>

#include "suma/core/errors.hpp"

namespace suma::loop {

void CandidateSearch::addScan(std::uint32_t id, double step_m) {
  if (id != travelled_.size()) throw Error("CandidateSearch: scan " + std::to_string(id) + " out of order");
  travelled_.push_back(travelled_.empty() ? 0.0 : travelled_.back() + step_m);
}

std::uint32_t CandidateSearch::lastEligible(std::uint32_t current) const {
  if (current >= travelled_.size() || current < config_.min_age_scans) return 0;
  const std::uint32_t by_age = current - config_.min_age_scans + 1;
  // travelled_ is non-decreasing: the scans left more than min_travel_m ago form a prefix.
  const double limit = travelled_[current] - config_.min_travel_m;
  const auto by_travel = static_cast<std::uint32_t>(
      std::lower_bound(travelled_.begin(), travelled_.begin() + current, limit) - travelled_.begin());
  return std::min(by_age, by_travel);
}

}  // namespace suma::loop
