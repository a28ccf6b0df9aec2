#include "suma/io/prefetcher.hpp"

#include <algorithm>

namespace suma::io {

Prefetcher::Prefetcher(const ScanSource& source, std::size_t depth, std::size_t begin, std::size_t end)
    : source_(source),
      depth_(std::max<std::size_t>(depth, 1)),
      end_(end == 0 ? source.size() : std::min(end, source.size())),
      next_read_(begin),
      thread_(&Prefetcher::run, this) {}

Prefetcher::~Prefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void Prefetcher::run() {
  for (;;) {
    std::size_t i;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [this] { return stop_ || queue_.size() < depth_; });
      if (stop_ || next_read_ >= end_) break;
      i = next_read_++;
    }
    Slot slot{i, std::nullopt, nullptr};
    try {
      slot.scan = source_.read(i);
    } catch (...) {
      slot.error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(std::move(slot));
    }
    cv_.notify_all();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  cv_.notify_all();
}

std::optional<Prefetcher::Item> Prefetcher::next() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return !queue_.empty() || done_; });
  if (queue_.empty()) return std::nullopt;
  Slot slot = std::move(queue_.front());
  queue_.pop_front();
  lock.unlock();
  cv_.notify_all();
  if (slot.error) std::rethrow_exception(slot.error);
  return Item{slot.index, std::move(*slot.scan)};
}

}  // namespace suma::io
