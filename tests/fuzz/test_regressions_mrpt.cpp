// The inputs the rawlog and NMEA fuzzers found (tests/fuzz/regressions/fuzz_rawlog/, fuzz_nmea/)
// and their seeds' sources, replayed through the fuzz targets' own input functions in the normal
// suite. A binary of its own (test_fuzz_regressions_mrpt): it needs io and hwdrivers but not the
// pipeline that the configuration readers of test_fuzz_regressions pull in, so the sanitizer subset
// of CI builds it cheaply (docs/reliability.md).
#include <gtest/gtest.h>

#include "fuzz_nmea_input.hpp"
#include "fuzz_rawlog_input.hpp"
#include "replay.hpp"
#include "test_data.hpp"

// The rawlog fuzzer's kept inputs, and its seeds' sources: mrpt-common's real rawlogs, whole.
TEST(FuzzRegressionsMrpt, RawlogReaderSurvivesEveryKeptInput) {
  g_live = 0;
  g_machine_refuses_large = true;
  EXPECT_GE(replay("fuzz_rawlog", "regressions", suma::fuzz::fuzzRawlogInput), 7u);
  g_machine_refuses_large = false;
  EXPECT_GE(replayDir("/usr/share/mrpt/datasets", suma::fuzz::fuzzRawlogInput, ".rawlog"), 13u);
}

// The 10-minute run's finding: a CActionCollection holding an observation where an action belongs
// made MRPT 2.5.8 dereference a null pointer (SIGSEGV in suma run). The file is refused instead,
// naming the object and what it holds; the kept input replays above.
TEST(FuzzRegressionsMrpt, ActionCollectionWithoutAnActionIsRefusedNotACrash) {
  const fs::path kept =
      fs::path(SUMA_FUZZ_DIR) / "regressions" / "fuzz_rawlog" / "action_collection_null_action_segv";
  const std::string path = (fs::temp_directory_path() / "suma_action_collection_null_action.rawlog").string();
  fs::copy_file(kept, path, fs::copy_options::overwrite_existing);
  try {
    suma::io::openSource(path);
    ADD_FAILURE() << "the corrupt rawlog was accepted";
  } catch (const suma::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("cannot read rawlog object 1"), std::string::npos) << what;
    EXPECT_NE(what.find("of a CActionCollection is a mrpt::obs::CObservationRotatingScan, not an action"),
              std::string::npos)
        << what;
  }
  fs::remove(path);
}

// The NMEA fuzzer's kept inputs, and its seeds: the real logs of the captures (nmea-fuzzy-cases.log
// among them, malformed on purpose).
TEST(FuzzRegressionsMrpt, NmeaSourceSurvivesEveryKeptInput) {
  replay("fuzz_nmea", "regressions", suma::fuzz::fuzzNmeaInput);
  SUMA_REQUIRE_CAPTURE(fuzzy, "nmea/nmea-fuzzy-cases.log");
  EXPECT_GE(replayDir(fs::path(fuzzy).parent_path(), suma::fuzz::fuzzNmeaInput, ".log"), 50u);
}
