#pragma once
// The replay of kept fuzz inputs (tests/fuzz/regressions/TARGET/) in the normal suite, and the
// allocation model it runs under. It defines the program's operator new and aligned_alloc: include
// it in exactly one source of a test binary (test_regressions.cpp, test_regressions_mrpt.cpp).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <new>
#include <vector>

#include <gtest/gtest.h>
#include <malloc.h>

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
// NOLINTBEGIN(cert-err58-cpp,misc-definitions-in-headers): one definition per test binary (above)
bool g_machine_refuses_large = false;
constexpr std::size_t kLargeAllocation = std::size_t{256} << 20, kLiveLimit = std::size_t{1} << 30;
std::size_t g_live = 0;  // the operator new heap while g_machine_refuses_large (one thread: the test's)
// NOLINTEND(cert-err58-cpp,misc-definitions-in-headers)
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
namespace {
void releaseCounted(void* p) noexcept {
  if (p != nullptr && g_machine_refuses_large) {
    const std::size_t n = malloc_usable_size(p);
    g_live -= n < g_live ? n : g_live;
  }
  std::free(p);
}
}  // namespace
void operator delete(void* p) noexcept { releaseCounted(p); }
void operator delete(void* p, std::size_t) noexcept { releaseCounted(p); }
// The aligned forms under the same model: MRPT's containers of over-aligned types (e.g.
// CObservationBearingRange's measurements) use them, and under ASan its own aligned new would
// abort on a stated 514 GB instead of throwing (the sanitizer subset's finding).
void* operator new(std::size_t size, std::align_val_t alignment) {
  if (g_machine_refuses_large && (size > kLargeAllocation || g_live + size > kLiveLimit))
    throw std::bad_alloc();
  if (size > (std::size_t{1} << 30)) {
    std::fprintf(stderr, "FAILED: an aligned allocation of %zu bytes for one input\n", size);
    std::abort();
  }
  const auto a = static_cast<std::size_t>(alignment);
  void* p = nullptr;
  if (posix_memalign(&p, a < sizeof(void*) ? sizeof(void*) : a, size == 0 ? 1 : size) != 0)
    throw std::bad_alloc();
  if (g_machine_refuses_large) g_live += malloc_usable_size(p);
  return p;
}
void operator delete(void* p, std::align_val_t) noexcept { releaseCounted(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { releaseCounted(p); }
// And the nothrow forms (std::stable_sort's temporary buffer): allocated by ASan's and released
// by the delete above, they were an alloc-dealloc mismatch.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return operator new(size);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  try {
    return operator new(size, alignment);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void operator delete(void* p, const std::nothrow_t&) noexcept { releaseCounted(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { releaseCounted(p); }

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
