#include "suma/deploy/process_resources.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <unistd.h>

#include <dirent.h>
#include <malloc.h>

namespace suma::deploy {

namespace {

std::int64_t residentKib() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return -1;
  unsigned long long size = 0, resident = 0;
  const int n = std::fscanf(f, "%llu %llu", &size, &resident);
  std::fclose(f);
  if (n != 2) return -1;
  const long page = ::sysconf(_SC_PAGESIZE);
  if (page <= 0) return -1;
  return static_cast<std::int64_t>(resident) * page / 1024;
}

std::int64_t openDescriptors() {
  DIR* d = ::opendir("/proc/self/fd");
  if (!d) return -1;
  const int own = ::dirfd(d);  // the listing's own descriptor is not the process's
  std::int64_t n = 0;
  while (const dirent* e = ::readdir(d)) {
    if (e->d_name[0] == '.') continue;
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0' || fd == own) continue;
    ++n;
  }
  ::closedir(d);
  return n;
}

std::int64_t threadCount() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return -1;
  char line[256];
  std::int64_t threads = -1;
  while (std::fgets(line, sizeof(line), f)) {
    long long v = 0;
    if (std::sscanf(line, "Threads: %lld", &v) == 1) {
      threads = v;
      break;
    }
  }
  std::fclose(f);
  return threads;
}

std::int64_t heapInUseKib() {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
  const struct mallinfo2 m = ::mallinfo2();
  return static_cast<std::int64_t>((m.uordblks + m.hblkhd) / 1024);
#else
  return -1;
#endif
}

}  // namespace

bool useFixedMallocThresholds(std::size_t mmap_threshold_bytes) {
#if defined(__GLIBC__)
  return ::mallopt(M_MMAP_THRESHOLD, static_cast<int>(mmap_threshold_bytes)) == 1;
#else
  (void)mmap_threshold_bytes;
  return false;
#endif
}

ProcessResources readProcessResources() {
  ProcessResources r;
  r.rss_kib = residentKib();
  r.open_fds = openDescriptors();
  r.threads = threadCount();
  r.heap_in_use_kib = heapInUseKib();
  return r;
}

void appendResourceCounters(std::vector<std::pair<std::string, std::int64_t>>& counters) {
  const ProcessResources r = readProcessResources();
  counters.emplace_back("rss_kib", r.rss_kib);
  counters.emplace_back("open_fds", r.open_fds);
  counters.emplace_back("threads", r.threads);
  counters.emplace_back("heap_in_use_kib", r.heap_in_use_kib);
}

}  // namespace suma::deploy
