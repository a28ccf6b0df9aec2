// libFuzzer target: every LCM message decoder of the deployment and the checks after decoding
// (ipc::decode<T>, then ipc::fromMessage where there is one). The first byte picks the type; the
// rest is the message as it would arrive on a channel. A decode may refuse (nullopt) and a check may
// throw suma::InputError; anything else (a crash, a sanitizer report, another exception) is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz_lcm_input.hpp"

namespace {

template <class T>
void writeSeed(const std::string& dir, int type, const char* name, const T& msg) {
  std::vector<std::uint8_t> bytes(1 + static_cast<std::size_t>(msg.getEncodedSize()));
  bytes[0] = static_cast<std::uint8_t>(type);
  msg.encode(bytes.data() + 1, 0, static_cast<int>(bytes.size() - 1));
  const std::string path = dir + "/" + name;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) std::abort();
  std::fclose(f);
}

// SUMA_FUZZ_WRITE_SEEDS=DIR: one valid message of each type (through the project's own encoders)
// written to DIR as seeds, then exit: libFuzzer starts from real messages, not from the 8-byte
// LCM fingerprints it would have to guess.
void writeSeeds(const std::string& dir) {
  using namespace suma;
  Scan scan;
  scan.timestamp_s = 1317034474.5;
  scan.points = {{1.0f, 2.0f, 3.0f, 0.5f}, {-4.0f, 5.0f, -0.5f, 0.1f}, {10.0f, 0.0f, 1.0f, 0.9f}};
  scan.time_offset_s = {0.0f, 0.05f, 0.09f};
  writeSeed(dir, 0, "scan", ipc::toMessage(scan, 7, "velodyne"));
  GnssFix fix;
  fix.timestamp_s = 1317034474.4;
  fix.latitude_deg = 49.03;
  fix.longitude_deg = 8.34;
  fix.altitude_m = 114.0;
  fix.horizontal_accuracy_m = 0.1;
  fix.vertical_accuracy_m = 0.2;
  fix.quality = 4;
  fix.hdop = 0.8;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-0.8, 0.3, -0.8);
  writeSeed(dir, 1, "gnss", ipc::toMessage(fix, "gps", T));
  ipc::WireEdge e;
  e.seq = 3;
  e.utime = 1;
  e.edge.from = 10;
  e.edge.to = 11;
  e.edge.kind = PoseGraphEdge::Kind::Loop;
  e.edge.T_from_to.translation() = Eigen::Vector3d(1.0, 0.0, 0.0);
  e.edge.information = Matrix6d::Identity();
  writeSeed(dir, 2, "edge", ipc::toMessage(e));
  ipc::Corrections c;
  c.revision = 2;
  c.edge_seq = 3;
  c.poses = {{0u, Eigen::Isometry3d::Identity()}, {1u, T}};
  writeSeed(dir, 3, "corrections", ipc::toMessage(c));
  writeSeed(dir, 4, "pose", pose_t{});
  scan_ack_t ack{};
  ack.acked_seq = 5;
  writeSeed(dir, 5, "scan_ack", ack);
  scan_end_t end{};
  end.sensor = "velodyne";
  end.last_seq = 9;
  end.num_scans = 10;
  writeSeed(dir, 6, "scan_end", end);
  writeSeed(dir, 7, "edge_ack", edge_ack_t{});
  status_t st{};
  st.process = "odometry";
  st.num_counters = 1;
  st.counter_names = {"scans"};
  st.counter_values = {3};
  writeSeed(dir, 8, "status", st);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("SUMA_FUZZ_WRITE_SEEDS")) {
    writeSeeds(dir);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return suma::fuzz::fuzzLcmInput(data, size);
}
