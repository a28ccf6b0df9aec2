// Writes an LCM log (lcm::LogFile, what lcm-logger writes) of a deployment's viewer-facing stream
// from a finished run: a pose_t per pose of poses_kitti.txt at 10 Hz, an odometry status_t every
// 10 scans, a map_points_t every 3 scans, the edge stream's edges (an odometry edge per scan; two
// loop edges, 12 -> 2 and 18 -> 6, the first sent twice as a resend would), and one corrected_poses_t
// (revision 1) at the end. The viewer's live test replays it. Usage: write_pose_log RUN_DIR LOG
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "lcm_log_event.hpp"
#include "suma/io/trajectory_io.hpp"
#include "suma/ipc/graph_codec.hpp"

namespace {

template <class T>
void write(lcm::LogFile& log, const char* channel, std::int64_t utime, const T& msg) {
  if (!suma::test::writeLogEvent(log, channel, utime, msg)) throw std::runtime_error("cannot write the log");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: write_pose_log RUN_DIR LOG\n");
    return 2;
  }
  try {
    const suma::Trajectory t = suma::io::readKittiPoses(std::string(argv[1]) + "/poses_kitti.txt");
    lcm::LogFile log(argv[2], "w");
    if (!log.good()) throw std::runtime_error(std::string("cannot open ") + argv[2]);
    const std::int64_t t0 = 1'700'000'000'000'000;
    suma::corrected_poses_t c{};
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::int64_t utime = t0 + static_cast<std::int64_t>(i) * 100'000;
      suma::pose_t p{};
      p.utime = utime;
      p.scan_id = static_cast<std::int64_t>(i);
      p.frame = "world";
      p.child_frame = "velodyne";
      double a[7];
      suma::ipc::poseToArray(t[i].T_world_sensor, a);
      for (int k = 0; k < 3; ++k) p.position[k] = a[k];
      for (int k = 0; k < 4; ++k) p.orientation[k] = a[3 + k];
      p.status = static_cast<std::int8_t>(i == 5 ? 3 : 0);  // one frame-to-frame scan, for the colour
      write(log, suma::ipc::kPoseChannel, utime, p);
      c.scan_id.push_back(p.scan_id);
      c.poses.insert(c.poses.end(), a, a + 7);
      if (i % 3 == 0) {  // the map stream: a ring of 200 points around the pose, 2 m below it
        suma::map_points_t m{};
        m.utime = utime;
        m.scan_id = p.scan_id;
        m.total_points = 200;
        for (int k = 0; k < 200; ++k) {
          const double a_k = 2 * 3.14159265358979 * k / 200;
          m.xyz.insert(m.xyz.end(),
                       {static_cast<float>(a[0] + 6 * std::cos(a_k)),
                        static_cast<float>(a[1] + 6 * std::sin(a_k)), static_cast<float>(a[2] - 2)});
        }
        m.num_values = static_cast<std::int32_t>(m.xyz.size());
        write(log, suma::ipc::kMapPointsChannel, utime, m);
      }
      if (i > 0) {  // the edge stream: this scan's odometry edge, and the loops at 12 and 18
        const auto edge = [&](std::int64_t seq, std::int64_t from, std::int64_t to, std::int8_t kind) {
          suma::pose_graph_edge_t e{};
          e.utime = utime;
          e.seq = seq;
          e.from_id = from;
          e.to_id = to;
          e.kind = kind;
          e.rotation[0] = 1;
          e.from_pose[3] = 1;
          write(log, suma::ipc::kEdgeChannel, utime, e);
        };
        const auto n = static_cast<std::int64_t>(i);
        edge(n - 1 + (n > 12) + (n > 18), n - 1, n, suma::pose_graph_edge_t::ODOMETRY);
        if (n == 12) edge(12, 2, 12, suma::pose_graph_edge_t::LOOP);
        if (n == 13) edge(12, 2, 12, suma::pose_graph_edge_t::LOOP);  // resent: the same seq
        if (n == 18) edge(19, 6, 18, suma::pose_graph_edge_t::LOOP);
      }
      if (i % 10 == 9) {
        suma::status_t s{};
        s.utime = utime;
        s.process = "odometry";
        s.pid = 1;
        s.lag_s = 0.01;
        s.num_counters = 1;
        s.counter_names = {"scans_processed"};
        s.counter_values = {static_cast<std::int64_t>(i + 1)};
        write(log, suma::ipc::kStatusChannel, utime, s);
      }
    }
    c.utime = t0 + static_cast<std::int64_t>(t.size()) * 100'000;
    c.graph_revision = 1;
    c.edge_seq = static_cast<std::int64_t>(t.size());
    c.num_poses = static_cast<std::int32_t>(c.scan_id.size());
    c.num_values = 7 * c.num_poses;
    write(log, suma::ipc::kCorrectionsChannel, c.utime, c);
    std::printf("write_pose_log: %zu poses into %s\n", t.size(), argv[2]);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "write_pose_log: %s\n", e.what());
    return 1;
  }
}
