// The viewer's pieces without a display: the camera's projection, report.json's loop events, the
// PLY reader's errors, the HTML report's embedding, the live feed's state from a recorded stream.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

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
  std::vector<char> buf(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm::LogEvent ev{};
  ev.timestamp = utime;
  ev.channel = channel;
  ev.datalen = static_cast<std::int32_t>(buf.size());
  ev.data = buf.data();
  ASSERT_EQ(log.writeEvent(&ev), 0);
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
