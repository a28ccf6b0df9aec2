#include "pcap_replay.hpp"

#include <chrono>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include <sys/socket.h>
#include <unistd.h>

#include <arpa/inet.h>
#include <netinet/in.h>

namespace suma::test {

ReplayResult replayPcap(const std::string& pcap, double speed, int port_offset) {
  ReplayResult r;
  std::ifstream f(pcap, std::ios::binary);
  const std::vector<unsigned char> d((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto u32 = [&](std::size_t o) {
    std::uint32_t v;
    std::memcpy(&v, &d[o], 4);
    return v;
  };
  if (d.size() < 24 || (u32(0) != 0xa1b2c3d4u && u32(0) != 0xa1b23c4du)) {
    r.error = pcap + ": not a little-endian classic pcap";
    return r;
  }
  const double tick = u32(0) == 0xa1b2c3d4u ? 1e-6 : 1e-9;
  const int sock = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (sock < 0) {
    r.error = "socket() failed";
    return r;
  }
  const auto start = std::chrono::steady_clock::now();
  double t0 = -1.0;
  std::size_t o = 24;
  while (o + 16 <= d.size()) {
    const double t = u32(o) + u32(o + 4) * tick;
    const std::size_t len = u32(o + 8);
    const std::size_t p = o + 16;
    o = p + len;
    if (o > d.size()) {
      r.error = pcap + ": the last record is cut short";
      break;
    }
    // Ethernet (14 bytes, type 0x0800), IPv4 (IHL words, protocol 17), UDP (8 bytes).
    if (len < 42 || d[p + 12] != 0x08 || d[p + 13] != 0x00 || d[p + 23] != 17) {
      ++r.skipped;
      continue;
    }
    const std::size_t ip = p + 14, udp = ip + std::size_t{4} * (d[ip] & 0x0fu);
    if (udp + 8 > o) {
      ++r.skipped;
      continue;
    }
    const int port = d[udp + 2] << 8 | d[udp + 3];
    const std::size_t udp_len = static_cast<std::size_t>(d[udp + 4] << 8 | d[udp + 5]);
    if (udp_len < 8 || udp + udp_len > o) {
      ++r.skipped;
      continue;
    }
    if (t0 < 0.0) t0 = t;
    if (speed > 0.0) {
      std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                std::chrono::duration<double>((t - t0) / speed)));
    }
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(port + port_offset));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::sendto(sock, &d[udp + 8], udp_len - 8, 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to)) > 0) {
      ++r.sent;
    }
  }
  ::close(sock);
  return r;
}

}  // namespace suma::test
