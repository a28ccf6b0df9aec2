// The viewer's pieces without a display: the camera's projection, report.json's loop events, the
// PLY reader's errors, the HTML report's embedding, the live feed's state from a recorded stream.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "lcm_log_event.hpp"
#include "suma/core/errors.hpp"
#include "suma/eval/report_html.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "suma/viewer/live_feed.hpp"
#include "suma/viewer/run_data.hpp"
#include "suma/viewer/scene_style.hpp"
#include "suma/viewer/view_camera.hpp"

namespace suma::viewer {
namespace {

template <class T>
void logEvent(lcm::LogFile& log, const char* channel, std::int64_t utime, const T& msg) {
  ASSERT_TRUE(suma::test::writeLogEvent(log, channel, utime, msg));
}

// The live feed on a recorded stream (lcm::LogFile, as lcm-logger writes): loop edges become the
// window's loop marks between the poses they join, each once although resent, odometry edges and
// undecodable messages do not; the newest map message is the current scan.
TEST(LiveFeed, LoopEdgesAndTheCurrentScanOfAStream) {
  const auto path = std::filesystem::temp_directory_path() / "suma_test_viewer_live.lcmlog";
  {
    lcm::LogFile log(path.string(), "w");
    ASSERT_TRUE(log.good());
    for (std::int64_t id = 0; id < 6; ++id) {
      pose_t p{};
      p.utime = 1000 + id;
      p.scan_id = id;
      p.frame = "world";
      p.child_frame = "velodyne";
      p.position[0] = 2.0 * static_cast<double>(id);
      p.orientation[0] = 1;
      logEvent(log, ipc::kPoseChannel, p.utime, p);
    }
    const auto edge = [&](std::int64_t seq, std::int64_t from, std::int64_t to, std::int8_t kind) {
      pose_graph_edge_t e{};
      e.seq = seq;
      e.from_id = from;
      e.to_id = to;
      e.kind = kind;
      e.rotation[0] = 1;
      e.from_pose[3] = 1;
      logEvent(log, ipc::kEdgeChannel, 2000 + seq, e);
    };
    edge(0, 0, 1, pose_graph_edge_t::ODOMETRY);
    edge(5, 1, 5, pose_graph_edge_t::LOOP);
    edge(5, 1, 5, pose_graph_edge_t::LOOP);  // a resend
    edge(6, 4, 0, pose_graph_edge_t::LOOP);
    edge(7, 2, 9, pose_graph_edge_t::LOOP);  // scan 9 not heard: no mark yet
    edge(8, 1, 2, 7);                        // no such kind: a bad message
    for (std::int64_t id : {1, 4}) {
      map_points_t m{};
      m.scan_id = id;
      m.xyz = {1.0f * static_cast<float>(id), 2, 3, 4, 5, 6};
      m.num_values = 6;
      m.total_points = 2;
      logEvent(log, ipc::kMapPointsChannel, 3000 + id, m);
    }
  }
  LiveFeed feed("file://" + path.string() + "?speed=0");
  for (int k = 0; k < 1000 && !feed.ended(); ++k) feed.poll(50);
  const LiveState st = feed.state();
  EXPECT_EQ(st.poses, 6u);
  EXPECT_EQ(st.bad_messages, 1u);
  ASSERT_EQ(st.loops.size(), 3u);
  EXPECT_EQ(st.loops[0], (std::pair<std::int64_t, std::int64_t>{1, 5}));
  EXPECT_EQ(st.current_scan_id, 4);
  ASSERT_EQ(st.current_scan.size(), 2u);
  EXPECT_FLOAT_EQ(st.current_scan[0].x(), 4.0f);
  RunData run;
  liveToRun(st, run);
  ASSERT_EQ(run.trajectory.size(), 6u);
  EXPECT_DOUBLE_EQ(run.trajectory[5].x(), 10.0);
  ASSERT_EQ(run.loops.size(), 2u);  // 2 -> 9 waits for scan 9
  EXPECT_EQ(run.loops[0].scan, 5u);
  EXPECT_EQ(run.loops[0].candidate, 1u);
  EXPECT_TRUE(run.loops[0].confirmed);
  EXPECT_EQ(run.loops[1].scan, 4u);
  EXPECT_EQ(run.loops[1].candidate, 0u);
  EXPECT_EQ(run.current_scan.size(), 2u);
  std::filesystem::remove(path);
}

/// A minimal LAS 1.4 file of point format 6 (30-byte records): the header fields the reader uses.
std::string lasBytes(std::uint64_t stated, std::size_t written, std::uint8_t format_byte = 6) {
  std::string h(375, '\0');
  const auto put = [&](std::size_t at, const auto& v) { std::memcpy(&h[at], &v, sizeof v); };
  h.replace(0, 4, "LASF");
  h[24] = 1;
  h[25] = 4;
  put(94, std::uint16_t{375});
  put(96, std::uint32_t{375});
  h[104] = static_cast<char>(format_byte);
  put(105, std::uint16_t{30});
  for (int k = 0; k < 3; ++k) {
    put(131 + 8 * k, 0.001);
    put(155 + 8 * k, 1000.0 * (k + 1));
    put(179 + 16 * k, 1000.0 * (k + 1) + 10.5);  // max
    put(187 + 16 * k, 1000.0 * (k + 1) - 3.25);  // min
  }
  put(247, stated);
  for (std::size_t i = 0; i < written; ++i) {
    std::string r(30, '\0');
    const std::int32_t q[3] = {static_cast<std::int32_t>(1000 * i), -500, 250};
    std::memcpy(&r[0], q, 12);
    const auto source = static_cast<std::uint16_t>(7 + i);
    std::memcpy(&r[20], &source, 2);
    h += r;
  }
  return h;
}

// map.las of any LAS writer: points less the origin, the point source ID as the scan; a clear
// error naming the file for what is no LAS, LAZ, or a count the file cannot hold.
TEST(RunData, LasMapIsReadOrRefusedByName) {
  const auto dir = std::filesystem::temp_directory_path() / "suma_test_viewer_las";
  std::filesystem::create_directories(dir);
  const auto las = dir / "map.las";
  std::ofstream(las, std::ios::binary) << lasBytes(3, 3);
  const Eigen::Vector3d origin = lasOrigin(las);
  EXPECT_EQ(origin, Eigen::Vector3d(996, 1996, 2996));  // floor of the minimum corner
  const MapPoints m = readLasMap(las, 0, origin);
  ASSERT_EQ(m.xyz.size(), 3u);
  EXPECT_NEAR(m.xyz[1].x(), 1000 + 1.0 - 996, 1e-4);
  EXPECT_NEAR(m.xyz[1].y(), 2000 - 0.5 - 1996, 1e-4);
  EXPECT_NEAR(m.xyz[1].z(), 3000 + 0.25 - 2996, 1e-4);
  EXPECT_EQ(m.created_scan[2], 9u);
  EXPECT_EQ(m.normal[0], Eigen::Vector3f::UnitZ());      // not suma's file: no normals
  EXPECT_EQ(readLasMap(las, 2, origin).xyz.size(), 2u);  // every k-th
  const auto refused = [&](const std::string& bytes, const std::string& why) {
    std::ofstream(las, std::ios::binary | std::ios::trunc) << bytes;
    try {
      readLasMap(las, 0, origin);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(las.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  refused(lasBytes(4, 3), "states 4 points, more than the file holds");
  refused(lasBytes(3, 3, 0x86), "compressed (LAZ)");
  refused("LASX" + lasBytes(3, 3).substr(4), "not a LAS file");
  refused(lasBytes(3, 3).substr(0, 200), "the LAS header is cut short");
  // A run with map.las but no UTM poses: the missing file is named.
  std::ofstream(las, std::ios::binary | std::ios::trunc) << lasBytes(3, 3);
  try {
    loadRun(dir, 1000, MapFile::Auto);
    ADD_FAILURE() << "no poses_utm_tum.txt, accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("poses_utm_tum.txt"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(ViewCamera, TargetAtTheCentreAndZUp) {
  ViewCamera c;
  c.target = {10, -5, 2};
  c.distance_m = 30;
  Eigen::Vector2d px;
  ASSERT_TRUE(c.project(c.target, 640, 480, px));
  EXPECT_NEAR(px.x(), 320, 1e-9);
  EXPECT_NEAR(px.y(), 240, 1e-9);
  ASSERT_TRUE(c.project(c.target + Eigen::Vector3d(0, 0, 3), 640, 480, px));
  EXPECT_LT(px.y(), 240);  // higher in the world is higher in the picture (row 0 at the top)
  EXPECT_FALSE(c.project(c.eye() - (c.target - c.eye()), 640, 480, px));  // behind the camera
  EXPECT_NEAR((c.eye() - c.target).norm(), 30, 1e-9);
}

TEST(ViewCamera, FitSeesEveryPoint) {
  const std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {200, 0, 0}, {200, 80, 3}, {-40, 60, -2}};
  for (const double aspect : {16.0 / 9.0, 0.5}) {
    const int w = static_cast<int>(480 * aspect), h = 480;
    const ViewCamera c = fitCamera(pts, aspect);
    for (const auto& p : pts) {
      Eigen::Vector2d px;
      ASSERT_TRUE(c.project(p, w, h, px));
      EXPECT_GT(px.x(), 0);
      EXPECT_LT(px.x(), w);
      EXPECT_GT(px.y(), 0);
      EXPECT_LT(px.y(), h);
    }
  }
}

TEST(RunData, LoopEventsOfAReport) {
  const std::string report = R"({"frames": 3, "loop_closure": {"enabled": true, "events": [
      {"scan": 120, "candidate": 4, "stage": "detect", "decision": "hypothesis", "reason": ""},
      {"scan": 125, "candidate": 7, "stage": "verify", "decision": "confirmed", "reason": ""},
      {"scan": 300, "candidate": 12, "stage": "detect", "decision": "rejected", "reason": "rms"}]}})";
  const auto loops = parseLoopEvents(report);
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_EQ(loops[0].scan, 125u);
  EXPECT_EQ(loops[0].candidate, 7u);
  EXPECT_TRUE(loops[0].confirmed);
  EXPECT_EQ(loops[1].scan, 300u);
  EXPECT_FALSE(loops[1].confirmed);
  EXPECT_TRUE(parseLoopEvents("{}").empty());
}

TEST(RunData, PlyThatIsNotSumasIsRefusedByName) {
  const auto path = std::filesystem::temp_directory_path() / "suma_viewer_bad.ply";
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n";
  try {
    readSurfelPly(path, 10);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path.string());
  }
  EXPECT_THROW(loadRun(std::filesystem::temp_directory_path() / "no_such_run_dir"), InputError);
}

TEST(SceneStyle, HeightRampHasNoTrajectoryRed) {
  for (int i = 0; i <= 100; ++i) {
    const Rgb c = heightRamp(i / 100.0);
    EXPECT_FALSE(c[0] > 170 && c[1] < 90 && c[2] < 90) << i;  // what check_picture.py calls red
  }
  EXPECT_EQ(next(next(next(MapColouring::Height))), MapColouring::Height);
}

TEST(ReportHtml, Base64AndEmbeddedImages) {
  EXPECT_EQ(eval::base64(""), "");
  EXPECT_EQ(eval::base64("f"), "Zg==");
  EXPECT_EQ(eval::base64("fo"), "Zm8=");
  EXPECT_EQ(eval::base64("foobar"), "Zm9vYmFy");
  const auto svg = std::filesystem::temp_directory_path() / "suma_viewer_fig.svg";
  std::ofstream(svg) << "<svg xmlns=\"http://www.w3.org/2000/svg\"/>";
  eval::HtmlReport r;
  r.title = "a <b> & c";
  r.numbers = {{"frames", "3"}};
  r.figures = {{"plot", svg.string(), ""}, {"gone", "/nonexistent.png", ""}};
  const std::string html = eval::htmlReport(r);
  EXPECT_NE(html.find("a &lt;b&gt; &amp; c"), std::string::npos);
  EXPECT_NE(html.find("src=\"data:image/svg+xml;base64," +
                      eval::base64("<svg xmlns=\"http://www.w3.org/2000/svg\"/>") + "\""),
            std::string::npos);
  EXPECT_NE(html.find("gone: not made"), std::string::npos);
  EXPECT_EQ(html.find("/nonexistent.png\""), std::string::npos);  // never referenced as a file
}

}  // namespace
}  // namespace suma::viewer
