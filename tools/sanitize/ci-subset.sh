#!/usr/bin/env bash
# ci-subset.sh targets|regex: the sanitizer subset that CI runs (.ci/run; docs/reliability.md,
# decision 92): the test binaries to build (SUMA_SANITIZE_TARGETS) and the ctest regex of their
# suites. The readers of what suma does not control (KITTI files, rawlogs, gnss.csv, the LCM
# decoders, the kept fuzz inputs of the rawlog and NMEA readers) and the CHOLMOD / GeographicLib
# code of graph and geo; not the GPU passes, the CLI, the deployment (tools/suma test --sanitize).
set -euo pipefail
targets="test_core test_io test_sources test_rawlog test_ipc test_graph test_geo test_fuzz_regressions_mrpt"
suites=(
  SensorGeometry InputError SensorFit Png Json Units Se3                  # test_core
  KittiBin Versions                                                       # test_io (Versions: test_ipc too)
  KittiRaw KittiOdometry Sources Prefetcher GnssCsv                       # test_sources
  RawlogReal RawlogRoundTrip RawlogBadInput TwoLidars RawlogWriter        # test_rawlog
  LcmScan LcmGnss                                                         # test_ipc
  EdgeResidual PoseGraph BackgroundOptimiser PositionPriors               # test_graph
  LocalFrame Utm UtmWkt Georef GnssFactors LasWriter                      # test_geo
  FuzzRegressionsMrpt                                                     # test_fuzz_regressions_mrpt
)
case "${1:-}" in
  targets) echo "$targets" ;;
  regex) (IFS='|'; echo "^(${suites[*]})\\.") ;;
  *) echo "usage: ci-subset.sh targets|regex" >&2; exit 2 ;;
esac
