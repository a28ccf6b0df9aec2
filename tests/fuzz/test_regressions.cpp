// Every input kept under tests/fuzz/regressions/TARGET/ (the crashes the fuzzers found) and their
// seeds, replayed through the fuzz target's own input function in the normal suite: a fixed bug
// stays fixed without libFuzzer (the LCM decoders' kept inputs: GraphCodec.* in test_deploy).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <new>
#include <vector>

#include <gtest/gtest.h>
#include <malloc.h>

#include "fuzz_files_input.hpp"
#include "fuzz_nmea_input.hpp"
#include "fuzz_rawlog_input.hpp"
#include "test_data.hpp"

// A reader that believes a stated length allocates for it before reading (the LCM decoders' bug the
// fuzzer found: status_t with 2^30 counters, 48 GB). An allocation that large is a failure here, as
// under ASan, not a bad_alloc that a catch would quietly turn into "not valid".
// Except for MRPT's rawlog deserialisers, which allocate every size a rawlog states before reading
// it (not suma's to change; decision 89): while a rawlog is replayed, this test stands for a machine
// with little memory, as the fuzz target does (tests/fuzz/fuzz_rawlog.cpp): an operator new above
// 256 MiB, or one that would take the live heap it counted above 1 GiB, throws std::bad_alloc; an
// aligned_alloc above 256 MiB (MRPT's aligned allocator, through suma's mrpt::aligned_malloc)
// returns null; the reader must refuse the file with a typed error (before the fix: SIGSEGV in
// MRPT's memset).
namespace {
bool g_machine_refuses_large = false;
constexpr std::size_t kLargeAllocation = std::size_t{256} << 20, kLiveLimit = std::size_t{1} << 30;
std::size_t g_live = 0;  // the operator new heap while g_machine_refuses_large (one thread: the test's)
}  // namespace

extern "C" void* aligned_alloc(std::size_t alignment, std::size_t size) {
  if (g_machine_refuses_large && size > kLargeAllocation) return nullptr;
  void* p = nullptr;
  return posix_memalign(&p, alignment < sizeof(void*) ? sizeof(void*) : alignment, size == 0 ? 1 : size) == 0
             ? p
             : nullptr;
}

void* operator new(std::size_t size) {
  if (g_machine_refuses_large && (size > kLargeAllocation || g_live + size > kLiveLimit))
    throw std::bad_alloc();
  if (size > (std::size_t{1} << 30)) {
    std::fprintf(stderr, "FAILED: an allocation of %zu bytes for one input\n", size);
    std::abort();
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) {
    if (g_machine_refuses_large) g_live += malloc_usable_size(p);
    return p;
  }
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  if (p != nullptr && g_machine_refuses_large) {
    const std::size_t n = malloc_usable_size(p);
    g_live -= n < g_live ? n : g_live;
  }
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }

namespace {

namespace fs = std::filesystem;

template <class Fn>
std::size_t replayDir(const fs::path& dir, Fn fn, const char* extension = nullptr) {
  std::size_t n = 0;
  if (!fs::exists(dir)) return 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (extension && e.path().extension() != extension) continue;
    std::ifstream in(e.path(), std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    SCOPED_TRACE(e.path().string());
    fn(bytes.data(), bytes.size());
    ++n;
  }
  return n;
}

template <class Fn>
std::size_t replay(const char* target, const char* seeds_or_regressions, Fn fn) {
  return replayDir(fs::path(SUMA_FUZZ_DIR) / seeds_or_regressions / target, fn);
}

}  // namespace

TEST(FuzzRegressions, FileReadersSurviveEveryKeptInput) {
  EXPECT_GE(replay("fuzz_files", "regressions", suma::fuzz::fuzzFilesInput), 1u);  // the YAML one
  EXPECT_GE(replay("fuzz_files", "seeds", suma::fuzz::fuzzFilesInput), 10u);
}

// The rawlog fuzzer's kept inputs, and its seeds' sources: mrpt-common's real rawlogs, whole.
TEST(FuzzRegressions, RawlogReaderSurvivesEveryKeptInput) {
  g_live = 0;
  g_machine_refuses_large = true;
  EXPECT_GE(replay("fuzz_rawlog", "regressions", suma::fuzz::fuzzRawlogInput), 5u);
  g_machine_refuses_large = false;
  EXPECT_GE(replayDir("/usr/share/mrpt/datasets", suma::fuzz::fuzzRawlogInput, ".rawlog"), 13u);
}

// The NMEA fuzzer's kept inputs, and its seeds: the real logs of the captures (nmea-fuzzy-cases.log
// among them, malformed on purpose).
TEST(FuzzRegressions, NmeaSourceSurvivesEveryKeptInput) {
  replay("fuzz_nmea", "regressions", suma::fuzz::fuzzNmeaInput);
  SUMA_REQUIRE_CAPTURE(fuzzy, "nmea/nmea-fuzzy-cases.log");
  EXPECT_GE(replayDir(fs::path(fuzzy).parent_path(), suma::fuzz::fuzzNmeaInput, ".log"), 50u);
}
