// suma run's map-capacity warnings (tools/cli/run_outputs.*): a return deferred at the edge of the
// active area is counted in the report only; one within the loop search radius is warned about,
// once, with its distance (docs/decisions.md 114).
#include <string>

#include <gtest/gtest.h>

#include "run_outputs.hpp"

namespace suma::cli {
namespace {

pipeline::ScanResult deferred(std::uint32_t scan, std::uint32_t surfels, double nearest_m) {
  pipeline::ScanResult r;
  r.index = scan;
  r.return_deferred = surfels;
  r.return_deferred_nearest_m = nearest_m;
  return r;
}

TEST(CapacityWarnings, WarnOnlyWhenWhatWaitsIsWithinTheLoopSearch) {
  RunSummary summary;
  CapacityWarnings capacity(2'750'000, 50.0);
  capacity.check(summary, pipeline::ScanResult{});  // nothing deferred
  EXPECT_EQ(summary.return_deferred_scans, 0u);
  capacity.check(summary, deferred(100, 5000, 90.0));
  capacity.check(summary, deferred(110, 3000, 70.0));
  EXPECT_TRUE(summary.warnings.empty()) << "the edge of the area waits without a warning";
  EXPECT_EQ(summary.return_deferred_scans, 2u);
  EXPECT_DOUBLE_EQ(summary.return_deferred_nearest_m, 70.0);

  capacity.check(summary, deferred(120, 4000, 21.8));
  ASSERT_EQ(summary.warnings.size(), 1u);
  const std::string& w = summary.warnings.front();
  EXPECT_NE(w.find("scan 120"), std::string::npos) << w;
  EXPECT_NE(w.find("21.8 m"), std::string::npos) << w;
  EXPECT_NE(w.find("loop search radius"), std::string::npos) << w;
  capacity.check(summary, deferred(130, 4000, 10.0));
  EXPECT_EQ(summary.warnings.size(), 1u) << "once per run";
  EXPECT_EQ(summary.return_deferred_scans, 4u);
  EXPECT_DOUBLE_EQ(summary.return_deferred_nearest_m, 10.0);
}

}  // namespace
}  // namespace suma::cli
