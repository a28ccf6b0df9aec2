#pragma once
// One input of the LCM decoder fuzz target (tests/fuzz/fuzz_lcm.cpp), shared with the regression
// test that replays every kept input in the normal suite (tests/fuzz/test_regressions.cpp). The
// first byte picks the type; the rest is the message as it would arrive on a channel. A decode may
// refuse (nullopt) and a check may throw suma::InputError; anything else is a bug.
#include <cstddef>
#include <cstdint>

#include "suma/core/errors.hpp"
#include "suma/ipc/gnss_codec.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "suma/ipc/scan_codec.hpp"

namespace suma::fuzz {

template <class T, class Check>
void decodeAndCheck(const std::uint8_t* data, std::size_t size, Check check) {
  const auto m = suma::ipc::decode<T>(data, size);
  if (!m) return;
  try {
    check(*m);
  } catch (const suma::InputError&) {
  }
}

inline int fuzzLcmInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t type = data[0] % 9;
  ++data;
  --size;
  using namespace suma;
  switch (type) {
    case 0:
      decodeAndCheck<scan_t>(data, size, [](const scan_t& m) { (void)ipc::fromMessage(m); });
      break;
    case 1:
      decodeAndCheck<gnss_t>(data, size, [](const gnss_t& m) {
        (void)ipc::fromMessage(m);
        (void)ipc::sensorFromGnss(m);
      });
      break;
    case 2:
      decodeAndCheck<pose_graph_edge_t>(data, size,
                                        [](const pose_graph_edge_t& m) { (void)ipc::fromMessage(m); });
      break;
    case 3:
      decodeAndCheck<corrected_poses_t>(data, size,
                                        [](const corrected_poses_t& m) { (void)ipc::fromMessage(m); });
      break;
    case 4:
      decodeAndCheck<pose_t>(data, size, [](const pose_t&) {});
      break;
    case 5:
      decodeAndCheck<scan_ack_t>(data, size, [](const scan_ack_t&) {});
      break;
    case 6:
      decodeAndCheck<scan_end_t>(data, size, [](const scan_end_t&) {});
      break;
    case 7:
      decodeAndCheck<edge_ack_t>(data, size, [](const edge_ack_t&) {});
      break;
    default:
      decodeAndCheck<status_t>(data, size, [](const status_t&) {});
      break;
  }
  return 0;
}

}  // namespace suma::fuzz
