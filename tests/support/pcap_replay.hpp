#pragma once
// Test tooling: replays a pcap capture's UDP datagrams to a local port, paced by the capture's own
// timestamps, as the sensor put them on the wire. Reading the packets is the driver's business
// (MRPT's CVelodyneScanner); this only resends payloads (classic pcap, Ethernet + IPv4 + UDP).
#include <cstddef>
#include <string>

namespace suma::test {

struct ReplayResult {
  std::size_t sent = 0;     ///< datagrams sent
  std::size_t skipped = 0;  ///< records that are no IPv4 UDP datagram
  std::string error;        ///< empty when the file was read to its end
};

/// Sends every UDP payload of `pcap` to 127.0.0.1 on the datagram's destination port (+ `port_offset`),
/// at the capture's timing divided by `speed` (0: back to back).
ReplayResult replayPcap(const std::string& pcap, double speed, int port_offset = 0);

}  // namespace suma::test
