#pragma once
// All metrics of one estimate against its ground truth: what `suma eval` reports.
#include <string>

#include "suma/eval/association.hpp"
#include "suma/eval/ate.hpp"
#include "suma/eval/drift.hpp"
#include "suma/eval/segment_metric.hpp"

namespace suma::eval {

struct EvalOptions {
  SegmentOptions segments = SegmentOptions::devkit();
  Alignment alignment = Alignment::kSe3;  ///< for the ATE
};

struct EvalReport {
  std::string est_name, gt_name;
  std::string format;  ///< "kitti" or "tum", for the report
  std::size_t est_total = 0, gt_total = 0, pairs = 0;
  bool by_timestamp = false;
  double max_dt_s = 0, worst_dt_s = 0;
  SegmentMetric segments;
  AteResult ate;
  EndDrift drift;
};

/// Needs at least 2 pairs (else InputError naming the estimate).
EvalReport evaluate(const PairedTrajectories& paired, const EvalOptions& options = {});

}  // namespace suma::eval
