#pragma once
// Read-ahead over a ScanSource: a background thread reads the next scans while the caller works on
// the current one. At most `depth` scans are held, so memory stays flat on any sequence length.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "suma/io/scan_source.hpp"

namespace suma::io {

class Prefetcher {
 public:
  struct Item {
    std::size_t index;
    Scan scan;
  };

  /// Reads scans [begin, end) of `source` in order; end = 0 means to the last scan.
  Prefetcher(const ScanSource& source, std::size_t depth = 4, std::size_t begin = 0, std::size_t end = 0);
  ~Prefetcher();
  Prefetcher(const Prefetcher&) = delete;
  Prefetcher& operator=(const Prefetcher&) = delete;

  /// The next scan in order; nullopt after the last. A scan the source could not read rethrows its
  /// InputError here, in order; calling next() again continues with the following scan.
  std::optional<Item> next();

 private:
  struct Slot {
    std::size_t index;
    std::optional<Scan> scan;
    std::exception_ptr error;
  };
  void run();

  const ScanSource& source_;
  const std::size_t depth_;
  const std::size_t end_;
  std::size_t next_read_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Slot> queue_;
  bool stop_ = false;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace suma::io
