#pragma once
// The LCM messages' utime: microseconds since the Unix epoch (internal to deploy).
#include <chrono>
#include <cstdint>

namespace suma::deploy::detail {

inline std::int64_t nowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace suma::deploy::detail
