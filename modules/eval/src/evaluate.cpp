#include "suma/eval/evaluate.hpp"

#include "suma/core/errors.hpp"

namespace suma::eval {

EvalReport evaluate(const PairedTrajectories& paired, const EvalOptions& options) {
  if (paired.est.size() < 2 || paired.est.size() != paired.gt.size()) {
    throw InputError(paired.est_name, InputError::kNoFrame,
                     "need at least 2 paired poses, have " + std::to_string(paired.est.size()));
  }
  EvalReport r;
  r.est_name = paired.est_name;
  r.gt_name = paired.gt_name;
  r.est_total = paired.est_total;
  r.gt_total = paired.gt_total;
  r.pairs = paired.est.size();
  r.by_timestamp = paired.by_timestamp;
  r.max_dt_s = paired.max_dt_s;
  r.worst_dt_s = paired.worst_dt_s;
  r.segments = computeSegmentMetric(paired.est, paired.gt, options.segments);
  r.ate = computeAte(paired.est, paired.gt, options.alignment);
  r.drift = computeEndDrift(paired.est, paired.gt);
  return r;
}

}  // namespace suma::eval
