// libFuzzer target: every LCM message decoder of modules/ipc and the checks after decoding
// (fromMessage). The first byte picks the type, the rest is the message. A decoder may refuse (nullopt),
// a check may throw suma::Error; anything else (a crash, another exception, a sanitizer report, a hang)
// is a finding. SUMA_FUZZ_SEEDS=DIR writes one valid message of each type there and exits (the seed
// corpus of tools/fuzz.sh).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "suma/core/errors.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "suma/ipc/scan_codec.hpp"

namespace {

using namespace suma;

template <class T>
void check(const std::uint8_t* data, std::size_t size) {
  const auto msg = ipc::decode<T>(data, size);
  if (!msg) return;
  try {
    if constexpr (std::is_same_v<T, scan_t>) {
      (void)ipc::fromMessage(*msg);
    } else if constexpr (std::is_same_v<T, pose_graph_edge_t> || std::is_same_v<T, corrected_poses_t>) {
      (void)ipc::fromMessage(*msg);
    }
  } catch (const suma::Error&) {
    // refused with a message: the contract
  }
  // (No re-encoding oracle: an LCM string with a NUL inside decodes whole but encodes up to the
  // NUL, so what decoded need not give its bytes back; suma never re-publishes a received message.)
}

template <class T>
void writeSeed(const std::string& dir, std::uint8_t selector, const T& msg) {
  std::vector<std::uint8_t> bytes(1 + static_cast<std::size_t>(msg.getEncodedSize()));
  bytes[0] = selector;
  msg.encode(bytes.data() + 1, 0, static_cast<int>(bytes.size() - 1));
  std::ofstream(dir + "/seed_" + std::to_string(selector), std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

void writeSeeds(const std::string& dir) {
  Scan scan;
  scan.timestamp_s = 12.5;
  for (int i = 0; i < 8; ++i) scan.points.push_back({1.0f * i, 2.0f, -1.0f, 0.5f});
  scan.time_offset_s.assign(8, 0.01f);
  writeSeed(dir, 0, ipc::toMessage(scan, 3, "velodyne"));
  ipc::WireEdge e;
  e.seq = 4;
  e.edge.from = 1;
  e.edge.to = 2;
  e.from_time_s = 12.4;
  e.to_time_s = 12.5;
  // Two GNSS fixes with the antenna calibration (decision 104): the nested gnss_t, its string.
  GnssFix f;
  f.timestamp_s = 12.45;
  f.latitude_deg = 49.01;
  f.longitude_deg = 8.41;
  f.altitude_m = 112.0;
  f.horizontal_accuracy_m = 0.5;
  f.vertical_accuracy_m = 1.0;
  f.quality = gnss_quality::kGps;
  e.fixes = {f, f};
  e.fixes[1].timestamp_s = 12.5;
  e.T_sensor_gnss = Eigen::Isometry3d(Eigen::Translation3d(0.1, 0.0, 0.8));
  writeSeed(dir, 1, ipc::toMessage(e));
  ipc::Corrections c;
  c.revision = 2;
  c.poses.push_back({0, Eigen::Isometry3d::Identity()});
  writeSeed(dir, 2, ipc::toMessage(c));
  writeSeed(dir, 3, edge_ack_t{});
  writeSeed(dir, 4, pose_t{});
  writeSeed(dir, 5, scan_ack_t{});
  writeSeed(dir, 6, scan_end_t{});
  writeSeed(dir, 7, status_t{});
  writeSeed(dir, 8, gnss_t{});
  Scan few;
  few.points.push_back({1.0f, 2.0f, 3.0f, 0.5f});
  writeSeed(dir, 9, ipc::mapPointsMessage({{4.0f, 5.0f, 6.0f}}, 7, 100, 10, &few));
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("SUMA_FUZZ_SEEDS")) {
    writeSeeds(dir);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t* m = data + 1;
  const std::size_t n = size - 1;
  switch (data[0] % 10) {
    case 0:
      check<scan_t>(m, n);
      break;
    case 1:
      check<pose_graph_edge_t>(m, n);
      break;
    case 2:
      check<corrected_poses_t>(m, n);
      break;
    case 3:
      check<edge_ack_t>(m, n);
      break;
    case 4:
      check<pose_t>(m, n);
      break;
    case 5:
      check<scan_ack_t>(m, n);
      break;
    case 6:
      check<scan_end_t>(m, n);
      break;
    case 7:
      check<status_t>(m, n);
      break;
    case 8:
      check<gnss_t>(m, n);
      break;
    default:
      check<map_points_t>(m, n);
      break;
  }
  return 0;
}
