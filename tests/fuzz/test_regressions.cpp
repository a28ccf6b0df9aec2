// Every input kept under tests/fuzz/regressions/fuzz_files/ (the crashes the file fuzzer found) and
// its seeds, replayed through the fuzz target's own input function in the normal suite: a fixed bug
// stays fixed without libFuzzer (the LCM decoders' kept inputs: GraphCodec.* in test_deploy; the
// rawlog and NMEA ones: test_regressions_mrpt.cpp).
#include <gtest/gtest.h>

#include "fuzz_files_input.hpp"
#include "replay.hpp"

TEST(FuzzRegressions, FileReadersSurviveEveryKeptInput) {
  EXPECT_GE(replay("fuzz_files", "regressions", suma::fuzz::fuzzFilesInput), 1u);  // the YAML one
  EXPECT_GE(replay("fuzz_files", "seeds", suma::fuzz::fuzzFilesInput), 10u);
}
