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
  EXPECT_GE(replay("fuzz_rawlog", "regressions", suma::fuzz::fuzzRawlogInput), 9u);
  g_machine_refuses_large = false;
  EXPECT_GE(replayDir("/usr/share/mrpt/datasets", suma::fuzz::fuzzRawlogInput, ".rawlog"), 13u);
}

namespace {

/// suma run's way into a rawlog (openSource) on a kept input: refused with an InputError naming the
/// copy, or opened; never a crash (each input crashed suma before its fix). Returns the error.
std::string openKept(const std::string& name) {
  const fs::path kept = fs::path(SUMA_FUZZ_DIR) / "regressions" / "fuzz_rawlog" / name;
  const std::string path = (fs::temp_directory_path() / ("suma_kept_" + name + ".rawlog")).string();
  fs::copy_file(kept, path, fs::copy_options::overwrite_existing);
  std::string what;
  try {
    suma::io::openSource(path);
  } catch (const suma::InputError& e) {
    what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
  }
  fs::remove(path);
  return what;
}

}  // namespace

// The 10-minute runs' findings (decisions 103, 105): MRPT 2.5.8's readers of objects suma never
// uses crashed suma run: a null dereference inside a CActionCollection (an observation where an
// action belongs; a CActionRobotMovement2D whose pose PDF reads back as no PDF), and a 4 KB file
// whose CObservationBeaconRanges grew a deque past 2 GB. suma passes over such objects without
// MRPT's readers: each file now reads whole and is refused for what it is, a rawlog without LiDAR.
TEST(FuzzRegressionsMrpt, CorruptObjectsSumaDoesNotUseAreNoCrash) {
  for (const char* name : {"action_collection_null_action_segv", "action_robot_movement_2d_null_pdf_segv",
                           "beacon_ranges_stated_deque_2GB"}) {
    const std::string what = openKept(name);
    EXPECT_NE(what.find("no LiDAR observations"), std::string::npos) << name << ": " << what;
    EXPECT_NE(what.find("CActionCollection x"), std::string::npos) << name << ": " << what;
  }
  EXPECT_NE(openKept("action_robot_movement_2d_null_pdf_segv").find("CActionCollection x14"),
            std::string::npos);
  EXPECT_NE(openKept("beacon_ranges_stated_deque_2GB").find("CObservationBeaconRanges x3"),
            std::string::npos);
}

// The NMEA fuzzer's kept inputs, and its seeds: the real logs of the captures (nmea-fuzzy-cases.log
// among them, malformed on purpose).
TEST(FuzzRegressionsMrpt, NmeaSourceSurvivesEveryKeptInput) {
  replay("fuzz_nmea", "regressions", suma::fuzz::fuzzNmeaInput);
  SUMA_REQUIRE_CAPTURE(fuzzy, "nmea/nmea-fuzzy-cases.log");
  EXPECT_GE(replayDir(fs::path(fuzzy).parent_path(), suma::fuzz::fuzzNmeaInput, ".log"), 50u);
}
