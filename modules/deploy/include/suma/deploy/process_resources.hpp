#pragma once
// What a long-running process holds of the operating system, read from /proc/self (Linux) for the
// status every deployment process sends (docs/reliability.md, "Long soak"): resident memory, open
// file descriptors, threads. A leak of any of them shows as a count that grows over hours.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace suma::deploy {

struct ProcessResources {
  std::int64_t rss_kib = -1;   ///< resident set (/proc/self/statm, pages x page size); -1: unknown
  std::int64_t open_fds = -1;  ///< entries of /proc/self/fd (the directory's own descriptor not counted)
  std::int64_t threads = -1;   ///< "Threads:" of /proc/self/status
  /// Bytes malloc has handed out and not had back (glibc's mallinfo2: arena chunks in use + mmapped
  /// chunks), in KiB: what a leak grows, where RSS also moves with fragmentation and first touches
  /// of big blocks; -1 without glibc 2.33.
  std::int64_t heap_in_use_kib = -1;
};

/// The malloc policy of a long-running deployment process (docs/decisions.md 100): blocks of
/// `mmap_threshold_bytes` and more are mapped on their own and given back to the system when freed.
/// glibc's default threshold is dynamic: each freed mapped block raises it to that block's size (up
/// to 32 MiB), so that later blocks of that size come from malloc's heaps, whose free space is kept,
/// not returned; over a long run the growing pose graph's factor and the scans' buffers then leave
/// the heaps ever larger with the memory in use flat (measured: the graph +3 KiB RSS per pose
/// beyond its heap, the odometry +43 MiB over 700 scans with its heap flat). A fixed threshold
/// turns that off (mallopt also fixes the trim threshold). Returns false where it cannot be set
/// (no glibc).
bool useFixedMallocThresholds(std::size_t mmap_threshold_bytes = std::size_t{128} * 1024);

/// Reads the figures; each one that cannot be read (no /proc) stays -1. Never throws. Tens of
/// microseconds (a /proc listing, two small reads, one walk of malloc's arenas): cheap at 1 Hz.
ProcessResources readProcessResources();

/// The figures as status counters: rss_kib, open_fds, threads, heap_in_use_kib (appended to
/// `counters`).
void appendResourceCounters(std::vector<std::pair<std::string, std::int64_t>>& counters);

}  // namespace suma::deploy
