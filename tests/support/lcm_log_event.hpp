#pragma once
// One LCM message as an event of an LCM log file (lcm::LogFile, what lcm-logger writes): the tests'
// recorded streams for the viewer (header only: write_pose_log, a plain program, uses it too).
#include <cstdint>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

namespace suma::test {

/// Encodes `msg` and writes it on `channel` at `utime`; false when the log cannot be written.
template <class T>
bool writeLogEvent(lcm::LogFile& log, const std::string& channel, std::int64_t utime, const T& msg) {
  std::vector<char> buf(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm::LogEvent ev{};
  ev.timestamp = utime;
  ev.channel = channel;
  ev.datalen = static_cast<std::int32_t>(buf.size());
  ev.data = buf.data();
  return log.writeEvent(&ev) == 0;
}

}  // namespace suma::test
