// Every input kept under tests/fuzz/regressions/fuzz_files/ (crashes the file fuzzer found) and its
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

#include "fuzz_files_input.hpp"

// A reader that believes a stated length allocates for it before reading (the LCM decoders' bug the
// fuzzer found: status_t with 2^30 counters, 48 GB). An allocation that large is a failure here, as
// under ASan, not a bad_alloc that a catch would quietly turn into "not valid".
void* operator new(std::size_t size) {
  if (size > (std::size_t{1} << 30)) {
    std::fprintf(stderr, "FAILED: an allocation of %zu bytes for one input\n", size);
    std::abort();
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

namespace fs = std::filesystem;

template <class Fn>
std::size_t replay(const char* target, const char* seeds_or_regressions, Fn fn) {
  const fs::path dir = fs::path(SUMA_FUZZ_DIR) / seeds_or_regressions / target;
  std::size_t n = 0;
  if (!fs::exists(dir)) return 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    SCOPED_TRACE(e.path().string());
    fn(bytes.data(), bytes.size());
    ++n;
  }
  return n;
}

}  // namespace

TEST(FuzzRegressions, FileReadersSurviveEveryKeptInput) {
  EXPECT_GE(replay("fuzz_files", "regressions", suma::fuzz::fuzzFilesInput), 1u);  // the YAML one
  EXPECT_GE(replay("fuzz_files", "seeds", suma::fuzz::fuzzFilesInput), 10u);
}
