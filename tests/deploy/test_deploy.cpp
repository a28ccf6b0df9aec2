// The pose-graph side of the deployment over real LCM (memq://: in-process, deterministic): the
// graph node and the odometry's LcmGraphLink on one LCM instance, handle() driven by the test.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include <unistd.h>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "netns.hpp"
#include "suma/core/errors.hpp"
#include "suma/deploy/edge_journal.hpp"
#include "suma/deploy/graph_node.hpp"
#include "suma/deploy/lcm_graph_link.hpp"
#include "suma/geo/geodesy.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "suma/pipeline/optimiser_link.hpp"

namespace suma::deploy {

namespace {

namespace fs = std::filesystem;

std::string tempJournal(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("suma_test_" + std::to_string(::getpid()) + "_" + name + ".jnl");
  fs::remove(p);
  return p.string();
}

Eigen::Isometry3d step(int k) {
  // A gentle left turn: 1 m forward, 0.1 rad yaw, a little roll so every axis is exercised.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(1.0, 0.01 * k, 0.0);
  T.linear() =
      (Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.002, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return T;
}

Matrix6d icpInformation() {
  Matrix6d I = Matrix6d::Identity() * 1e4;
  I(2, 2) = 2e3;
  I(0, 3) = I(3, 0) = 10.0;
  return I;
}

// An odometry run of n scans: poses, odometry edges, and (optionally) a loop from the last scan
// back to scan 0, as the pipeline emits them (addPose, then its odometry edge; the loop last).
struct Drive {
  std::vector<Eigen::Isometry3d> poses;
  std::vector<PoseGraphEdge> edges;   // in emission order
  std::vector<int> pose_before_edge;  // edges[i] is emitted after addPose(pose_before_edge[i])
};

Drive makeDrive(int n, bool loop) {
  Drive d;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(5.0, -2.0, 0.5);
  d.poses.push_back(T);
  for (int k = 1; k < n; ++k) {
    const Eigen::Isometry3d inc = step(k);
    // The odometry drifts: the measured increment is off a little from the pose it reports next.
    T = T * inc;
    d.poses.push_back(T);
    PoseGraphEdge e;
    e.from = static_cast<std::uint32_t>(k - 1);
    e.to = static_cast<std::uint32_t>(k);
    e.T_from_to = inc;
    e.information = icpInformation();
    d.edges.push_back(e);
    d.pose_before_edge.push_back(k);
  }
  if (loop) {
    PoseGraphEdge e;
    e.kind = PoseGraphEdge::Kind::Loop;
    e.from = 0;
    e.to = static_cast<std::uint32_t>(n - 1);
    Eigen::Isometry3d Z = d.poses[0].inverse() * d.poses[static_cast<std::size_t>(n - 1)];
    Z.translation() += Eigen::Vector3d(0.3, -0.2, 0.05);  // the drift the loop reveals
    e.T_from_to = Z;
    e.information = icpInformation();
    d.edges.push_back(e);
    d.pose_before_edge.push_back(n - 1);
  }
  return d;
}

void feed(LcmGraphLink& link, const Drive& d) {
  std::size_t e = 0;
  for (std::size_t k = 0; k < d.poses.size(); ++k) {
    link.addPose(static_cast<std::uint32_t>(k), 0.1 * static_cast<double>(k), d.poses[k]);
    while (e < d.edges.size() && d.pose_before_edge[e] == static_cast<int>(k)) link.addEdge(d.edges[e++]);
  }
}

// Dispatches everything queued (and what the handlers publish in turn).
void pump(lcm::LCM& bus, GraphNode* node, LcmGraphLink* link) {
  for (int round = 0; round < 1000; ++round) {
    int handled = 0;
    while (bus.handleTimeout(0) > 0) ++handled;
    bool published = node != nullptr && node->poll();
    if (link != nullptr) handled += static_cast<int>(link->poll());
    if (handled == 0 && !published) return;
  }
}

std::size_t countRecords(const std::string& path, std::uint8_t type) {
  std::size_t n = 0;
  EdgeJournal j(path, [&](std::uint8_t t, const std::vector<std::uint8_t>&) { n += t == type ? 1 : 0; });
  return n;
}

void expectSameEdge(const PoseGraphEdge& a, const PoseGraphEdge& b, double tol) {
  EXPECT_EQ(a.from, b.from);
  EXPECT_EQ(a.to, b.to);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_LE((a.T_from_to.matrix() - b.T_from_to.matrix()).cwiseAbs().maxCoeff(), tol);
  EXPECT_EQ(a.information, b.information);
}

GraphNodeOptions nodeOptions(const std::string& journal) {
  GraphNodeOptions o;
  o.journal_path = journal;
  return o;
}

}  // namespace

TEST(GraphCodec, EdgeRoundTrips) {
  ipc::WireEdge w;
  w.seq = 17;
  w.utime = 1317019200123456;
  w.edge.from = 4;
  w.edge.to = 4000000000u;
  w.edge.kind = PoseGraphEdge::Kind::Loop;
  w.edge.T_from_to = step(3);
  w.edge.information = icpInformation();
  w.T_world_from = step(7);
  const pose_graph_edge_t m = ipc::toMessage(w);
  EXPECT_EQ(m.kind, pose_graph_edge_t::LOOP);
  const ipc::WireEdge r = ipc::fromMessage(m);
  EXPECT_EQ(r.seq, 17);
  EXPECT_EQ(r.utime, w.utime);
  expectSameEdge(r.edge, w.edge, 1e-15);
  EXPECT_LE((r.T_world_from.matrix() - w.T_world_from.matrix()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(GraphCodec, InvalidEdgesAreInputErrors) {
  ipc::WireEdge w;
  w.seq = 3;
  pose_graph_edge_t good = ipc::toMessage(w);
  auto expectBad = [](const pose_graph_edge_t& m) {
    try {
      ipc::fromMessage(m);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), ipc::kEdgeChannel);
    }
  };
  pose_graph_edge_t m = good;
  m.seq = -1;
  expectBad(m);
  m = good;
  m.to_id = -5;
  expectBad(m);
  m = good;
  m.kind = 7;
  expectBad(m);
  m = good;
  m.information[8] = NAN;
  expectBad(m);
  m = good;
  m.rotation[0] = 2.0;
  expectBad(m);
  EXPECT_NO_THROW(ipc::fromMessage(good));
}

TEST(GraphCodec, DecodeRefusesWrongTypeTruncatedAndHugeLengths) {
  ipc::Corrections c;
  c.revision = 2;
  c.poses = {{0, Eigen::Isometry3d::Identity()}, {1, step(1)}};
  const corrected_poses_t m = ipc::toMessage(c);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  ASSERT_TRUE(ipc::decode<corrected_poses_t>(bytes.data(), bytes.size()));
  EXPECT_EQ(ipc::fromMessage(*ipc::decode<corrected_poses_t>(bytes.data(), bytes.size())).poses.size(), 2u);
  EXPECT_FALSE(ipc::decode<corrected_poses_t>(bytes.data(), bytes.size() - 1));  // truncated
  EXPECT_FALSE(ipc::decode<edge_ack_t>(bytes.data(), bytes.size()));             // wrong type
  std::vector<std::uint8_t> huge = bytes;  // num_poses = 2^31 - 1 with the right type hash
  huge[32] = 0x7f;
  huge[33] = huge[34] = huge[35] = 0xff;
  EXPECT_FALSE(ipc::decode<corrected_poses_t>(huge.data(), huge.size()));
  EXPECT_FALSE(ipc::decode<pose_graph_edge_t>(nullptr, 0));
}

// tools/fuzz.sh found it (tests/fuzz/regressions/fuzz_ipc/status_t-2e31-counters): a 64-byte
// status_t stating 2^31 counters made the decoder allocate gigabytes of strings.
TEST(GraphCodec, StatusDecodeWalksTheCountersBeforeTheDecoderAllocates) {
  status_t st;
  st.process = "odometry";
  st.num_counters = 2;
  st.counter_names = {"scans_received", "decode_errors"};
  st.counter_values = {5, 0};
  st.last_error = "";
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(st.getEncodedSize()));
  st.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const auto back = ipc::decode<status_t>(bytes.data(), bytes.size());
  ASSERT_TRUE(back);
  EXPECT_EQ(back->counter_names[1], "decode_errors");
  EXPECT_EQ(back->counter_values[0], 5);
  EXPECT_FALSE(ipc::decode<status_t>(bytes.data(), bytes.size() - 1));  // truncated
  // num_counters (after hash, utime, process, pid, revision, lag_s, queue_depth) = 2^31 - 1
  std::vector<std::uint8_t> huge = bytes;
  const std::size_t at = 16 + 4 + st.process.size() + 1 + 4 + 8 + 8 + 4;
  huge[at] = 0x7f;
  huge[at + 1] = huge[at + 2] = huge[at + 3] = 0xff;
  EXPECT_FALSE(ipc::decode<status_t>(huge.data(), huge.size()));
  // The fuzzer's input itself (its first byte chose the type).
  const std::string found = suma::test::readWholeFile(
      fs::path(SUMA_SOURCE_DIR) / "tests/fuzz/regressions/fuzz_ipc/status_t-2e31-counters");
  ASSERT_EQ(found.size(), 65u);
  EXPECT_FALSE(ipc::decode<status_t>(found.data() + 1, found.size() - 1));
}

// tools/fuzz.sh found it (tests/fuzz/regressions/fuzz_ipc/pose_t-negative-string-length): lcm-gen's
// decoders take a negative string length and compute length - 1 (signed overflow for INT_MIN).
TEST(GraphCodec, StringLengthsAreCheckedBeforeTheGeneratedDecoder) {
  pose_t p;
  p.frame = "world";
  p.child_frame = "velodyne";
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(p.getEncodedSize()));
  p.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  ASSERT_TRUE(ipc::decode<pose_t>(bytes.data(), bytes.size()));
  EXPECT_EQ(ipc::decode<pose_t>(bytes.data(), bytes.size())->child_frame, "velodyne");
  for (const std::uint8_t first : {0x80, 0xff, 0x00}) {  // INT_MIN, -1, 0: the frame's length
    std::vector<std::uint8_t> bad = bytes;
    bad[24] = first;
    bad[25] = bad[26] = bad[27] = first == 0x80 ? 0x00 : first;
    EXPECT_FALSE(ipc::decode<pose_t>(bad.data(), bad.size())) << int(first);
  }
  scan_end_t e;
  e.sensor = "velodyne";
  std::vector<std::uint8_t> end(static_cast<std::size_t>(e.getEncodedSize()));
  e.encode(end.data(), 0, static_cast<int>(end.size()));
  ASSERT_TRUE(ipc::decode<scan_end_t>(end.data(), end.size()));
  end[16] = 0x80;
  end[17] = end[18] = end[19] = 0x00;
  EXPECT_FALSE(ipc::decode<scan_end_t>(end.data(), end.size()));
  const std::string found = suma::test::readWholeFile(
      fs::path(SUMA_SOURCE_DIR) / "tests/fuzz/regressions/fuzz_ipc/pose_t-negative-string-length");
  ASSERT_FALSE(found.empty());
  EXPECT_FALSE(ipc::decode<pose_t>(found.data() + 1, found.size() - 1));
}

namespace {

GnssFix testFix(double t, double lat, double lon) {
  GnssFix f;
  f.timestamp_s = t;
  f.latitude_deg = lat;
  f.longitude_deg = lon;
  f.altitude_m = 110.5;
  f.horizontal_accuracy_m = 0.3;
  f.vertical_accuracy_m = 0.6;
  f.quality = gnss_quality::kGps;
  f.num_satellites = 9;
  f.hdop = 0.9;
  return f;
}

std::vector<std::uint8_t> encoded(const pose_graph_edge_t& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

void putInt32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k)
    b[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (24 - 8 * k));
}

// hash(8) utime seq from_id to_id kind translation rotation information from_pose from_time_s to_time_s.
constexpr std::size_t kNumFixesAt = 8 + 4 * 8 + 1 + 3 * 8 + 4 * 8 + 36 * 8 + 7 * 8 + 2 * 8;

}  // namespace

TEST(GraphCodec, EdgeWithFixesAndCalibrationRoundTrips) {
  ipc::WireEdge w;
  w.seq = 9;
  w.edge.from = 3;
  w.edge.to = 4;
  w.edge.T_from_to = step(2);
  w.from_time_s = 1317019200.25;
  w.to_time_s = 1317019200.35;
  w.fixes = {testFix(1317019200.3, 49.01, 8.41), testFix(1317019200.4, 49.0101, 8.4102)};
  w.fixes[1].roll_rad = 0.01;
  w.fixes[1].pitch_rad = -0.02;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-0.3, 0.1, 0.9);
  w.T_sensor_gnss = T;
  const pose_graph_edge_t m = ipc::toMessage(w);
  EXPECT_EQ(m.num_fixes, 2);
  const std::vector<std::uint8_t> bytes = encoded(m);
  const auto back = ipc::decode<pose_graph_edge_t>(bytes.data(), bytes.size());
  ASSERT_TRUE(back);
  const ipc::WireEdge r = ipc::fromMessage(*back);
  EXPECT_FALSE(r.fixes_only);
  expectSameEdge(r.edge, w.edge, 1e-15);
  EXPECT_EQ(r.from_time_s, w.from_time_s);
  EXPECT_EQ(r.to_time_s, w.to_time_s);
  ASSERT_EQ(r.fixes.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(r.fixes[k].timestamp_s, w.fixes[k].timestamp_s, 1e-6);  // microseconds on the wire
    EXPECT_EQ(r.fixes[k].latitude_deg, w.fixes[k].latitude_deg);
    EXPECT_EQ(r.fixes[k].longitude_deg, w.fixes[k].longitude_deg);
    EXPECT_EQ(r.fixes[k].altitude_m, w.fixes[k].altitude_m);
    EXPECT_NEAR(r.fixes[k].horizontal_accuracy_m, 0.3, 1e-12);
    EXPECT_NEAR(r.fixes[k].vertical_accuracy_m, 0.6, 1e-12);
    EXPECT_EQ(r.fixes[k].quality, gnss_quality::kGps);
    EXPECT_EQ(r.fixes[k].num_satellites, 9);
  }
  EXPECT_EQ(r.fixes[1].roll_rad, 0.01);
  EXPECT_EQ(r.fixes[1].pitch_rad, -0.02);
  ASSERT_TRUE(r.T_sensor_gnss.has_value());
  EXPECT_LE((r.T_sensor_gnss->matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  // Without fixes the prefix is fixed: num_fixes where the byte walk expects it, nothing after.
  ipc::WireEdge none;
  const std::vector<std::uint8_t> plain = encoded(ipc::toMessage(none));
  EXPECT_EQ(plain.size(), kNumFixesAt + 4);
  const auto p = ipc::decode<pose_graph_edge_t>(plain.data(), plain.size());
  ASSERT_TRUE(p);
  EXPECT_TRUE(ipc::fromMessage(*p).fixes.empty());
  EXPECT_FALSE(ipc::fromMessage(*p).T_sensor_gnss.has_value());
}

TEST(GraphCodec, FixesEntryRoundTrips) {
  ipc::WireEdge w;
  w.seq = 120;
  w.fixes_only = true;
  w.fixes = {testFix(100.0, 49.0, 8.4)};
  const pose_graph_edge_t m = ipc::toMessage(w);
  EXPECT_EQ(m.kind, pose_graph_edge_t::FIXES);
  const std::vector<std::uint8_t> bytes = encoded(m);
  const ipc::WireEdge r = ipc::fromMessage(*ipc::decode<pose_graph_edge_t>(bytes.data(), bytes.size()));
  EXPECT_TRUE(r.fixes_only);
  EXPECT_EQ(r.seq, 120);
  ASSERT_EQ(r.fixes.size(), 1u);
  EXPECT_FALSE(r.T_sensor_gnss.has_value());
  ipc::WireEdge empty;
  empty.fixes_only = true;
  EXPECT_TRUE(ipc::fromMessage(ipc::toMessage(empty)).fixes_only);
}

TEST(GraphCodec, InvalidFixesAndTimesAreInputErrors) {
  ipc::WireEdge w;
  w.seq = 5;
  w.fixes = {testFix(10.0, 49.0, 8.4)};
  const pose_graph_edge_t good = ipc::toMessage(w);
  auto expectBad = [](const pose_graph_edge_t& m, const char* what) {
    try {
      ipc::fromMessage(m);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), ipc::kEdgeChannel) << what;
      EXPECT_EQ(e.frame(), 5) << what;
    }
  };
  pose_graph_edge_t m = good;
  m.from_time_s = NAN;
  expectBad(m, "NaN time");
  m = good;
  m.to_time_s = INFINITY;
  expectBad(m, "infinite time");
  m = good;
  m.num_fixes = -1;
  expectBad(m, "negative num_fixes");
  m = good;
  m.num_fixes = 2;
  expectBad(m, "num_fixes above the fixes");
  m = good;
  m.fixes[0].latitude_deg = 91.0;
  expectBad(m, "latitude out of range");
  m = good;
  m.fixes[0].has_sensor_from_gnss = 1;
  for (double& v : m.fixes[0].sensor_from_gnss) v = 2.0;
  expectBad(m, "a calibration that is not rigid");
  EXPECT_NO_THROW(ipc::fromMessage(good));
}

TEST(GraphCodec, EdgeDecodeWalksTheFixesBeforeTheDecoderAllocates) {
  ipc::WireEdge w;
  w.fixes = {testFix(10.0, 49.0, 8.4), testFix(11.0, 49.0, 8.4)};
  const std::vector<std::uint8_t> bytes = encoded(ipc::toMessage(w));
  ASSERT_TRUE(ipc::decode<pose_graph_edge_t>(bytes.data(), bytes.size()));
  for (std::size_t cut = 1; cut < bytes.size() - kNumFixesAt; cut += 7)  // truncated anywhere in the fixes
    EXPECT_FALSE(ipc::decode<pose_graph_edge_t>(bytes.data(), bytes.size() - cut)) << cut;
  std::vector<std::uint8_t> longer = bytes;  // a byte after the last fix
  longer.push_back(0);
  EXPECT_FALSE(ipc::decode<pose_graph_edge_t>(longer.data(), longer.size()));
  // num_fixes = 2^31 - 1 in a short message: refused by the walk, before lcm-gen's resize (which
  // would allocate 2^31 gnss_t, hundreds of GB).
  std::vector<std::uint8_t> huge(bytes.begin(), bytes.begin() + static_cast<long>(kNumFixesAt + 4));
  putInt32(huge, kNumFixesAt, 0x7fffffffu);
  EXPECT_FALSE(ipc::decode<pose_graph_edge_t>(huge.data(), huge.size()));
  std::vector<std::uint8_t> negative = bytes;
  putInt32(negative, kNumFixesAt, 0xffffffffu);
  EXPECT_FALSE(ipc::decode<pose_graph_edge_t>(negative.data(), negative.size()));
  // The first nested gnss_t's sensor string (after its utime) with a negative, zero or too large
  // length: lcm-gen's decoder would compute length - 1 (undefined for INT_MIN).
  const std::size_t sensor_at = kNumFixesAt + 4 + 8;
  for (const std::uint32_t len : {0x80000000u, 0xffffffffu, 0u, 0x7fffffffu}) {
    std::vector<std::uint8_t> bad = bytes;
    putInt32(bad, sensor_at, len);
    EXPECT_FALSE(ipc::decode<pose_graph_edge_t>(bad.data(), bad.size())) << len;
  }
  // The second fix's string too.
  const std::size_t second_at = sensor_at + 4 + std::string("gnss").size() + 1 + 223 + 8;
  std::vector<std::uint8_t> bad = bytes;
  ASSERT_EQ(bad[second_at + 3], 5u) << "the second fix's sensor length (\"gnss\" and its NUL)";
  putInt32(bad, second_at, 0x80000000u);
  EXPECT_FALSE(ipc::decode<pose_graph_edge_t>(bad.data(), bad.size()));
}

TEST(GraphNode, AllEdgesArriveAreJournaledAndAcknowledged) {
  const std::string journal = tempJournal("all");
  lcm::LCM bus("memq://");
  ASSERT_TRUE(bus.good());
  const Drive d = makeDrive(30, false);
  {
    GraphNode node(bus, nodeOptions(journal));
    LcmGraphLink link(bus);
    feed(link, d);
    pump(bus, &node, &link);
    EXPECT_EQ(node.ackedSeq(), 28);
    EXPECT_EQ(link.unacknowledged(), 0u);
    EXPECT_EQ(link.stats().acked_seq, 28);
    EXPECT_EQ(link.stats().edges_resent, 0u);
    EXPECT_EQ(node.numPoses(), 30u);
    const auto edges = node.edges();
    ASSERT_EQ(edges.size(), d.edges.size());
    for (std::size_t i = 0; i < edges.size(); ++i) {
      EXPECT_EQ(edges[i].seq, static_cast<std::int64_t>(i));
      expectSameEdge(edges[i].edge, d.edges[i], 1e-15);
    }
    // The node anchors at the first pose and chains the odometry edges: its estimates are the
    // odometry's poses.
    const auto poses = node.poses();
    EXPECT_LE((poses.back().second.matrix() - d.poses.back().matrix()).cwiseAbs().maxCoeff(), 1e-9);
    const status_t s = node.status();
    EXPECT_EQ(s.process, "graph");
    EXPECT_EQ(s.num_counters, static_cast<std::int32_t>(s.counter_names.size()));
    EXPECT_EQ(node.stats().edges_journaled, 29u);
  }
  EXPECT_EQ(countRecords(journal, 1), 29u);
  fs::remove(journal);
}

TEST(GraphNode, LostEdgeIsResentOnGapAndOnTimeout) {
  const std::string journal = tempJournal("lost");
  lcm::LCM bus("memq://");
  GraphNode node(bus, nodeOptions(journal));
  LcmGraphLinkOptions lo;
  lo.resend_timeout_s = 0.05;
  lo.drop_first_send = [](std::int64_t seq) { return seq == 5 || seq == 20; };
  LcmGraphLink link(bus, lo);
  const Drive d = makeDrive(21, false);
  feed(link, d);
  pump(bus, &node, &link);
  // 5 came back at the node's request (it saw 6 without 5).
  EXPECT_EQ(node.ackedSeq(), 19);
  EXPECT_GE(node.stats().edges_out_of_order, 1u);
  EXPECT_GE(link.stats().resend_requests, 1u);
  EXPECT_GE(link.stats().edges_resent, 1u);
  EXPECT_EQ(link.unacknowledged(), 0u);
  // The last edge lost: nothing after it reveals the gap, the timeout resends it.
  PoseGraphEdge last = d.edges.back();
  last.from = 20;
  last.to = 21;
  link.addPose(21, 2.1, d.poses.back() * last.T_from_to);
  link.addEdge(last);
  pump(bus, &node, &link);
  EXPECT_EQ(node.ackedSeq(), 19);
  EXPECT_EQ(link.unacknowledged(), 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  EXPECT_EQ(link.poll(), 1u);
  pump(bus, &node, &link);
  EXPECT_EQ(node.ackedSeq(), 20);
  EXPECT_EQ(link.unacknowledged(), 0u);
  EXPECT_EQ(link.stats().edges_dropped_by_hook, 2u);
  EXPECT_EQ(node.numPoses(), 22u);
  EXPECT_EQ(countRecords(journal, 1), 21u);
  fs::remove(journal);
}

TEST(GraphNode, NodeStartedLaterGetsEverythingResent) {
  const std::string journal = tempJournal("later");
  lcm::LCM bus("memq://");
  LcmGraphLink link(bus);
  feed(link, makeDrive(12, false));
  pump(bus, nullptr, &link);  // nobody listens: all lost
  EXPECT_EQ(link.unacknowledged(), 11u);
  GraphNode node(bus, nodeOptions(journal));  // announces: resend after -1
  pump(bus, &node, &link);
  EXPECT_EQ(node.ackedSeq(), 10);
  EXPECT_EQ(link.unacknowledged(), 0u);
  EXPECT_EQ(link.stats().edges_resent, 11u);
  fs::remove(journal);
}

TEST(GraphNode, RestartFromJournalGivesTheSameGraphAndCorrections) {
  const std::string journal = tempJournal("restart");
  lcm::LCM bus("memq://");
  const Drive d = makeDrive(40, true);
  LcmGraphLink link(bus);
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> first, second;
  std::vector<ipc::WireEdge> edges_a;
  std::int64_t revision_a = 0;
  {
    GraphNode a(bus, nodeOptions(journal));
    feed(link, d);
    pump(bus, &a, &link);
    a.finish();
    pump(bus, &a, &link);
    first = link.takeCorrections();
    revision_a = a.revision();
    edges_a = a.edges();
    EXPECT_GE(revision_a, 1);
    EXPECT_EQ(link.stats().revision, revision_a);
  }
  ASSERT_EQ(first.size(), 40u);
  // The loop moved the end (the drift it revealed), so the corrections are not the odometry.
  EXPECT_GT((first.back().second.translation() - d.poses.back().translation()).norm(), 0.05);
  {
    GraphNode b(bus, nodeOptions(journal));
    EXPECT_EQ(b.stats().edges_replayed, d.edges.size());
    EXPECT_EQ(b.revision(), revision_a);  // revisions survive the restart
    EXPECT_EQ(b.ackedSeq(), static_cast<std::int64_t>(d.edges.size()) - 1);
    const auto edges_b = b.edges();
    ASSERT_EQ(edges_b.size(), edges_a.size());
    for (std::size_t i = 0; i < edges_a.size(); ++i) {
      EXPECT_EQ(edges_b[i].seq, edges_a[i].seq);
      EXPECT_EQ(edges_b[i].utime, edges_a[i].utime);
      expectSameEdge(edges_b[i].edge, edges_a[i].edge, 0.0);
    }
    b.finish();
    pump(bus, &b, &link);
    EXPECT_GT(b.revision(), revision_a);
    second = link.takeCorrections();
    EXPECT_EQ(link.stats().corrections_stale, 0u);
  }
  ASSERT_EQ(second.size(), first.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < first.size(); ++k) {
    EXPECT_EQ(first[k].first, second[k].first);
    worst = std::max(worst, (first[k].second.matrix() - second[k].second.matrix()).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 1e-6) << "the restarted node converged elsewhere";
  fs::remove(journal);
}

TEST(GraphNode, TornJournalTailIsDroppedAndCounted) {
  const std::string journal = tempJournal("torn");
  lcm::LCM bus("memq://");
  {
    GraphNode a(bus, nodeOptions(journal));
    LcmGraphLink link(bus);
    feed(link, makeDrive(8, false));
    pump(bus, &a, &link);
    ASSERT_EQ(a.ackedSeq(), 6);
  }
  const auto intact = fs::file_size(journal);
  {
    // A crash in the middle of a record: its length says 400 bytes, 11 made it to disk.
    std::ofstream f(journal, std::ios::binary | std::ios::app);
    const unsigned char partial[15] = {0x90, 0x01, 0, 0, 1, 0xaa, 0xbb, 0xcc, 0xdd, 1, 2, 3, 4, 5, 6};
    f.write(reinterpret_cast<const char*>(partial), sizeof(partial));
  }
  {
    GraphNode b(bus, nodeOptions(journal));
    EXPECT_EQ(b.stats().journal_torn_records, 1u);
    EXPECT_EQ(b.stats().journal_torn_bytes, 15u);
    EXPECT_EQ(b.ackedSeq(), 6);
    EXPECT_EQ(b.numPoses(), 8u);
    EXPECT_NE(b.lastError().find("torn"), std::string::npos);
  }
  EXPECT_EQ(fs::file_size(journal), intact);  // truncated back to the intact end
  fs::remove(journal);
}

TEST(EdgeJournal, BadCrcEndsTheJournalAndWrongMagicIsRefused) {
  const std::string path = tempJournal("crc");
  const std::uint8_t a[3] = {1, 2, 3}, b[4] = {4, 5, 6, 7};
  {
    EdgeJournal j(path, [](std::uint8_t, const std::vector<std::uint8_t>&) {});
    j.append(1, a, 3);
    j.append(1, b, 4);
    j.sync();
  }
  {
    std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(-2, std::ios::end);
    f.put('\x5a');  // inside the last record's CRC
  }
  std::vector<std::vector<std::uint8_t>> got;
  {
    EdgeJournal j(path, [&](std::uint8_t, const std::vector<std::uint8_t>& p) { got.push_back(p); });
    EXPECT_EQ(j.replay().records, 1u);
    EXPECT_EQ(j.replay().torn, 1u);
    EXPECT_EQ(j.replay().torn_bytes, 13u);
  }
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], (std::vector<std::uint8_t>{1, 2, 3}));
  { std::ofstream(path, std::ios::binary | std::ios::trunc) << "not a journal at all"; }
  EXPECT_THROW(EdgeJournal(path, [](std::uint8_t, const std::vector<std::uint8_t>&) {}), InputError);
  EXPECT_EQ(fs::file_size(path), 20u);  // left as it was
  fs::remove(path);
}

TEST(EdgeJournal, TruncateToUndoesAFailedBatch) {
  const std::string path = tempJournal("undo");
  const std::uint8_t a[2] = {9, 8};
  {
    EdgeJournal j(path, [](std::uint8_t, const std::vector<std::uint8_t>&) {});
    j.append(1, a, 2);
    const std::uint64_t good = j.sizeBytes();
    j.append(1, a, 2);
    j.append(2, a, 1);
    j.truncateTo(good);
    EXPECT_EQ(j.sizeBytes(), good);
    EXPECT_THROW(j.truncateTo(good + 1), Error);
    j.append(3, a, 1);  // appends continue from the cut
    j.sync();
  }
  std::vector<std::uint8_t> types;
  EdgeJournal j(path, [&](std::uint8_t t, const std::vector<std::uint8_t>&) { types.push_back(t); });
  EXPECT_EQ(types, (std::vector<std::uint8_t>{1, 3}));
  EXPECT_EQ(j.replay().torn, 0u);
  fs::remove(path);
}

TEST(GraphNode, MalformedTruncatedAndWrongTypeMessagesAreCounted) {
  const std::string journal = tempJournal("malformed");
  lcm::LCM bus("memq://");
  GraphNode node(bus, nodeOptions(journal));
  LcmGraphLink link(bus);
  const std::uint8_t junk[5] = {1, 2, 3, 4, 5};
  ipc::WireEdge w;
  const pose_graph_edge_t edge = ipc::toMessage(w);
  std::vector<std::uint8_t> ebytes(static_cast<std::size_t>(edge.getEncodedSize()));
  edge.encode(ebytes.data(), 0, static_cast<int>(ebytes.size()));
  pose_t pose{};
  pose_graph_edge_t nan_edge = edge;
  nan_edge.translation[1] = NAN;
  for (const char* ch : {ipc::kEdgeChannel, ipc::kAckChannel, ipc::kCorrectionsChannel}) {
    bus.publish(ch, junk, sizeof(junk));                                           // malformed
    bus.publish(ch, ebytes.data(), static_cast<unsigned int>(ebytes.size() - 3));  // truncated
    bus.publish(ch, &pose);                                                        // wrong type
  }
  bus.publish(ipc::kEdgeChannel, &nan_edge);  // the right type, an impossible edge
  pump(bus, &node, &link);
  EXPECT_EQ(node.stats().decode_errors, 3u);
  EXPECT_EQ(node.stats().invalid_messages, 1u);
  EXPECT_EQ(link.stats().decode_errors, 6u);
  EXPECT_EQ(node.ackedSeq(), -1);
  // Both keep working.
  feed(link, makeDrive(5, false));
  pump(bus, &node, &link);
  EXPECT_EQ(node.ackedSeq(), 3);
  EXPECT_EQ(link.unacknowledged(), 0u);
  fs::remove(journal);
}

TEST(LcmGraphLink, StaleCorrectionsAreIgnoredAndNewPosesAreCarried) {
  lcm::LCM bus("memq://");
  LcmGraphLink link(bus);
  for (std::uint32_t k = 0; k < 5; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = k;
    link.addPose(k, k, T);
  }
  auto publish = [&](std::int64_t revision, double shift) {
    ipc::Corrections c;
    c.revision = revision;
    for (std::uint32_t k = 0; k < 3; ++k) {  // the optimiser knew scans 0..2
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = Eigen::Vector3d(k, shift, 0.0);
      c.poses.emplace_back(k, T);
    }
    const corrected_poses_t m = ipc::toMessage(c);
    bus.publish(ipc::kCorrectionsChannel, &m);
    pump(bus, nullptr, &link);
  };
  publish(5, 1.0);
  publish(3, 7.0);  // older than 5: stale
  auto got = link.takeCorrections();
  ASSERT_EQ(got.size(), 5u);
  for (const auto& [id, T] : got) {
    EXPECT_NEAR(T.translation().y(), 1.0, 1e-12) << id;  // 3 and 4 carried with 2
    EXPECT_NEAR(T.translation().x(), id, 1e-12);
  }
  EXPECT_EQ(link.stats().corrections_stale, 1u);
  EXPECT_EQ(link.stats().revision, 5);
  publish(5, 9.0);  // the same revision again: stale
  EXPECT_TRUE(link.takeCorrections().empty());
  publish(6, 2.0);
  got = link.takeCorrections();
  ASSERT_EQ(got.size(), 5u);
  EXPECT_NEAR(got[4].second.translation().y(), 2.0, 1e-12);
  EXPECT_EQ(link.stats().corrections_stale, 2u);
  EXPECT_EQ(link.stats().corrections_applied, 2u);
}

namespace {

// The online GNSS drive of tests/pipeline (OptimiserLinkGnss): 250 m on a 60 m radius, 1 m and 0.1 s
// per scan, odometry with a 0.3 mrad heading bias (9 m off at the end), fixes with 0.3 m noise and
// every 25th 18 m off (multipath), here through the deployment: LcmGraphLink -> GraphNode.
constexpr double kT0 = 1317019200.0;  // epoch seconds: the fixes' utime rounding is exercised

Eigen::Isometry3d arcAt(int i) {
  const double a = i / 60.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(60.0 * std::sin(a), 60.0 * (1.0 - std::cos(a)), 0.0);
  return T;
}

struct GnssDrive {
  std::vector<Eigen::Isometry3d> truth, dead_reckoning;
  std::vector<PoseGraphEdge> edges;                             // edges[i - 1]: i - 1 -> i
  std::vector<GnssFix> fixes;                                   // fixes[i]: at scan i's time
  Eigen::Isometry3d T_enu_map = Eigen::Isometry3d::Identity();  // the truth's
};

GnssDrive makeGnssDrive(int n) {
  const geo::LocalFrame enu(geo::Geodetic{49.0, 8.4, 110.0});
  Eigen::Isometry3d T_enu_map = Eigen::Isometry3d::Identity();
  T_enu_map.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_enu_map.translation() = Eigen::Vector3d(30.0, -20.0, 1.0);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  const Eigen::Isometry3d bias(Eigen::AngleAxisd(0.0003, Eigen::Vector3d::UnitZ()));
  Matrix6d icp = Matrix6d::Zero();
  icp.diagonal() << 4e4, 2e4, 8e4, 9e6, 6e6, 3e6;
  GnssDrive d;
  d.T_enu_map = T_enu_map;
  for (int i = 0; i < n; ++i) {
    d.truth.push_back(arcAt(i));
    if (i == 0) {
      d.dead_reckoning.push_back(arcAt(0));
    } else {
      PoseGraphEdge e;
      e.from = static_cast<std::uint32_t>(i - 1);
      e.to = static_cast<std::uint32_t>(i);
      e.T_from_to = arcAt(i - 1).inverse() * arcAt(i) * bias;
      e.information = icp;
      d.edges.push_back(e);
      d.dead_reckoning.push_back(orthonormalised(d.dead_reckoning.back() * e.T_from_to));
    }
    Eigen::Vector3d p =
        T_enu_map * d.truth.back().translation() + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (i % 25 == 12) p += Eigen::Vector3d(15.0, -10.0, 0.0);
    const geo::Geodetic g = enu.toWgs84(p);
    GnssFix f;
    f.timestamp_s = kT0 + 0.1 * i;
    f.latitude_deg = g.latitude_deg;
    f.longitude_deg = g.longitude_deg;
    f.altitude_m = g.altitude_m;
    f.horizontal_accuracy_m = 0.3;
    f.vertical_accuracy_m = 0.3;
    f.quality = gnss_quality::kGps;
    d.fixes.push_back(f);
  }
  return d;
}

/// The odometry's side as suma odometry drives it: per scan the corrections taken, the pose, its
/// edge, then the fixes whose time the scan reached (they ride on the next edge); at the end the
/// FIXES entry, answered. Returns the entry's seq.
std::int64_t feedGnss(lcm::LCM& bus, GraphNode& node, LcmGraphLink& link, const GnssDrive& d, bool fixes) {
  std::vector<Eigen::Isometry3d> cur;
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    for (const auto& [id, T] : link.takeCorrections()) cur[id] = T;
    cur.push_back(i == 0 ? d.dead_reckoning[0] : orthonormalised(cur.back() * d.edges[i - 1].T_from_to));
    link.addPose(static_cast<std::uint32_t>(i), kT0 + 0.1 * static_cast<double>(i), cur.back());
    if (i > 0) link.addEdge(d.edges[i - 1]);
    if (fixes) link.addFixes({d.fixes[i]}, std::nullopt);
    pump(bus, &node, &link);
  }
  const std::int64_t seq = link.sendFixes();
  pump(bus, &node, &link);
  return seq;
}

/// What the node does with its link, replayed on an in-process OptimiserLink(gnss = true) from the
/// journaled (decoded) edges: fixes before each edge, the poses chained in the link's corrected
/// frame, corrections taken after each edge, the FIXES entry's update.
std::vector<Eigen::Isometry3d> inProcess(const std::vector<ipc::WireEdge>& edges, bool gnss) {
  pipeline::OptimiserLinkOptions o;
  o.gnss = gnss;
  pipeline::OptimiserLink ref(o);
  std::vector<Eigen::Isometry3d> est;
  const auto take = [&] {
    for (const auto& [id, T] : ref.takeCorrections()) est[id] = T;
  };
  for (const ipc::WireEdge& w : edges) {
    for (const GnssFix& f : w.fixes) ref.addFix(f);
    if (w.fixes_only) {
      if (gnss) {
        ref.updateGnss();
      } else {
        ref.requestOptimisation();
      }
      ref.waitIdle();
      take();
      continue;
    }
    if (est.empty()) {
      est.push_back(orthonormalised(w.T_world_from));
      ref.addPose(w.edge.from, w.from_time_s, est.back());
    }
    if (w.edge.to == est.size()) {
      est.push_back(orthonormalised(est[w.edge.from] * w.edge.T_from_to));
      ref.addPose(w.edge.to, w.to_time_s, est.back());
    }
    ref.addEdge(w.edge);
    if (gnss) take();
  }
  return est;
}

double maxError(const std::vector<Eigen::Isometry3d>& a, const std::vector<Eigen::Isometry3d>& truth) {
  double e = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    e = std::max(e, (a[i].translation() - truth[i].translation()).norm());
  return e;
}

/// The largest horizontal error on the Earth, as tests/pipeline's OptimiserLinkGnss measures it: the
/// online estimate's ENU against the truth's, both re-centred on their first scan.
double maxEnuError(const std::vector<Eigen::Isometry3d>& a, const GnssDrive& d, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d e0 = T * a[0].translation(), t0 = d.T_enu_map * d.truth[0].translation();
  double e = 0.0;
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    const Eigen::Vector3d p = T * a[i].translation() - e0, q = d.T_enu_map * d.truth[i].translation() - t0;
    e = std::max(e, (p - q).head<2>().norm());
  }
  return e;
}

std::int64_t counter(const status_t& s, const std::string& name) {
  for (int i = 0; i < s.num_counters; ++i) {
    if (s.counter_names[i] == name) return s.counter_values[i];
  }
  ADD_FAILURE() << "no counter " << name;
  return -1;
}

}  // namespace

TEST(GraphNodeGnss, FixesInTheEdgeStreamBendTheChainAsInProcess) {
  const std::string journal = tempJournal("gnss");
  lcm::LCM bus("memq://");
  const GnssDrive d = makeGnssDrive(250);
  LcmGraphLink link(bus);
  GraphNode node(bus, nodeOptions(journal));
  const std::int64_t fixes_seq = feedGnss(bus, node, link, d, true);
  EXPECT_EQ(fixes_seq, 249);  // 249 edges, then the entry
  EXPECT_GE(link.correctionsEdgeSeq(), fixes_seq) << "the FIXES entry is answered";
  EXPECT_EQ(link.unacknowledged(), 0u);
  EXPECT_EQ(link.stats().fixes_sent, 250u);
  std::vector<Eigen::Isometry3d> got(d.truth.size());
  for (const auto& [id, T] : link.takeCorrections()) got[id] = T;
  const auto g = node.gnssGeoreference();
  ASSERT_TRUE(g.has_value());
  const double odometry = maxError(d.dead_reckoning, d.truth), bent = maxEnuError(got, d, g->T_enu_map);
  EXPECT_GT(odometry, 5.0);
  // Measured 5.58 -> 0.554 m, as in process (tests/pipeline, OptimiserLinkGnss: the same 0.554 m).
  EXPECT_LT(bent, 0.6) << "odometry alone " << odometry << " m, bent " << bent << " m";
  const status_t s = node.status();
  EXPECT_EQ(counter(s, "gnss_active"), 1);
  EXPECT_EQ(counter(s, "gnss_fixes"), 250);
  EXPECT_GT(counter(s, "gnss_updates"), 10);
  EXPECT_EQ(counter(s, "gnss_gated_out"), 10) << "the 10 multipath fixes";
  EXPECT_GE(counter(s, "gnss_priors"), 235);
  EXPECT_EQ(counter(s, "gnss_fixes_entries"), 1);
  EXPECT_EQ(counter(s, "gnss_odometry_sigma_um"), 20000) << "the biased odometry found drifting";
  // The same calls in process give the same poses: the schedule does not depend on the threads.
  const std::vector<ipc::WireEdge> edges = node.edges();
  ASSERT_EQ(edges.size(), 250u);
  EXPECT_TRUE(edges.back().fixes_only);
  EXPECT_NEAR(edges[5].from_time_s, kT0 + 0.5, 1e-9);
  EXPECT_NEAR(edges[5].to_time_s, kT0 + 0.6, 1e-9);
  const std::vector<Eigen::Isometry3d> ref = inProcess(edges, true);
  const auto poses = node.poses();
  ASSERT_EQ(poses.size(), ref.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    worst = std::max(worst, (poses[k].second.matrix() - ref[k].matrix()).cwiseAbs().maxCoeff());
    worst = std::max(worst, (got[k].matrix() - ref[k].matrix()).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 1e-9);
  fs::remove(journal);
}

TEST(GraphNodeGnss, WithoutFixesTheNodeOptimisesAsBefore) {
  const std::string journal = tempJournal("gnss_none");
  lcm::LCM bus("memq://");
  const Drive d = makeDrive(40, true);
  LcmGraphLink link(bus);
  GraphNode node(bus, nodeOptions(journal));
  feed(link, d);
  pump(bus, &node, &link);
  node.finish();
  pump(bus, &node, &link);
  const auto got = link.takeCorrections();
  EXPECT_EQ(counter(node.status(), "gnss_active"), 0);
  EXPECT_EQ(counter(node.status(), "gnss_fixes"), 0);
  EXPECT_EQ(link.stats().fixes_sent, 0u);
  // A plain in-process link (no GNSS options) fed the same edges, one more optimisation at the end.
  std::vector<ipc::WireEdge> edges = node.edges();
  ipc::WireEdge end;
  end.fixes_only = true;
  edges.push_back(end);
  const std::vector<Eigen::Isometry3d> ref = inProcess(edges, false);
  ASSERT_EQ(got.size(), ref.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < ref.size(); ++k)
    worst = std::max(worst, (got[k].second.matrix() - ref[k].matrix()).cwiseAbs().maxCoeff());
  EXPECT_LE(worst, 1e-6);  // the loop's optimisation and the last one may coalesce: converged alike
  EXPECT_GT((got.back().second.translation() - d.poses.back().translation()).norm(), 0.05)
      << "the loop moved it";
  fs::remove(journal);
}

TEST(GraphNodeGnss, RestartReplaysTheFixesToTheSameGraph) {
  const std::string journal = tempJournal("gnss_restart");
  lcm::LCM bus("memq://");
  const GnssDrive d = makeGnssDrive(120);
  LcmGraphLink link(bus);
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> first;
  std::int64_t revision_a = 0, fixes_seq = 0;
  {
    GraphNode a(bus, nodeOptions(journal));
    fixes_seq = feedGnss(bus, a, link, d, true);
    first = a.poses();
    revision_a = a.revision();
    EXPECT_GT(counter(a.status(), "gnss_updates"), 3);
  }
  GraphNode b(bus, nodeOptions(journal));
  EXPECT_EQ(b.stats().edges_replayed, static_cast<std::uint64_t>(fixes_seq + 1));
  EXPECT_EQ(counter(b.status(), "gnss_fixes"), 120);
  EXPECT_EQ(counter(b.status(), "gnss_fixes_entries"), 1);
  const auto second = b.poses();
  ASSERT_EQ(second.size(), first.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < first.size(); ++k) {
    EXPECT_EQ(first[k].first, second[k].first);
    worst = std::max(worst, (first[k].second.matrix() - second[k].second.matrix()).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 1e-9) << "the replay took another path";
  // It answers with the replay's last result (the FIXES entry's), above the old revision.
  pump(bus, &b, &link);
  EXPECT_GT(b.revision(), revision_a);
  EXPECT_GE(link.correctionsEdgeSeq(), fixes_seq);
  fs::remove(journal);
}

}  // namespace suma::deploy
