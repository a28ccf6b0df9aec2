// The driver shim and the odometry's LCM side over real LCM in process (memq://), on a real KITTI
// raw drive (0048, 22 scans): lossless delivery (with lost packets resent), live dropping of
// superseded scans, the end of the stream, and malformed messages.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "suma/deploy/driver_node.hpp"
#include "suma/deploy/odometry_node.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/ipc/gnss_codec.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "suma/ipc/scan_codec.hpp"
#include "test_data.hpp"

namespace suma::deploy {

namespace {

/// Runs lcm.handle in a thread for the lifetime of the object.
class Handler {
 public:
  explicit Handler(lcm::LCM& bus)
      : thread_([this, &bus] {
          while (!stop_) bus.handleTimeout(5);
        }) {}
  ~Handler() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

bool samePoints(const Scan& a, const Scan& b) {
  return a.points.size() == b.points.size() &&
         std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Point)) == 0;
}

/// The odometry side's loop without a pipeline: takes every scan, optionally sleeps, says done.
struct Consumer {
  std::vector<std::int64_t> seqs;
  std::vector<Scan> scans;
  void run(OdometryNode& node, double work_s = 0.0, double timeout_s = 30.0) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!node.ended() && std::chrono::steady_clock::now() < until) {
      const auto in = node.next(0.02);
      node.poll();
      if (!in) continue;
      if (work_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(work_s));
      seqs.push_back(in->seq);
      scans.push_back(in->scan);
      node.done(*in, Eigen::Isometry3d::Identity(), 0);
    }
  }
};

}  // namespace

TEST(DeployNodes, LosslessDeliversEveryScanInOrderAndTheEnd) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto source = io::openSource(drive);
  lcm::LCM bus("memq://");
  OdometryNodeOptions oo;
  oo.lossless = true;
  // Lose the first send of three scans: the driver's resend must fill the gaps.
  std::set<std::int64_t> lost{0, 5, 21};
  std::mutex lost_mutex;
  oo.drop_received = [&](std::int64_t seq) {
    std::lock_guard<std::mutex> lock(lost_mutex);
    return lost.erase(seq) > 0;
  };
  OdometryNode node(bus, oo);
  std::int64_t gnss = 0;
  struct GnssCount {
    std::int64_t* n;
    void on(const lcm::ReceiveBuffer*, const std::string&, const gnss_t* m) {
      *n += std::isfinite(m->latitude_deg);
    }
  } gc{&gnss};
  bus.subscribe(ipc::kGnssChannel, &GnssCount::on, &gc);
  DriverNodeOptions dopt;
  dopt.lossless = true;
  dopt.window = 3;
  dopt.resend_timeout_s = 0.2;
  DriverNode driver(bus, dopt);
  Handler handler(bus);
  std::thread producer([&] { driver.run(*source); });
  Consumer c;
  c.run(node);
  producer.join();

  ASSERT_EQ(c.seqs.size(), source->size());
  for (std::size_t i = 0; i < c.seqs.size(); ++i) {
    EXPECT_EQ(c.seqs[i], static_cast<std::int64_t>(i));
    EXPECT_TRUE(samePoints(c.scans[i], source->read(i))) << "scan " << i << " differs from the source";
  }
  const auto d = driver.stats();
  EXPECT_EQ(d.scans_published, source->size());
  EXPECT_GE(d.scans_resent, 3u);
  EXPECT_EQ(d.acked_seq, static_cast<std::int64_t>(source->size()) - 1);
  EXPECT_TRUE(d.end_acknowledged) << driver.lastError();
  EXPECT_EQ(d.gnss_published, source->gnss().size());
  EXPECT_GT(d.gnss_published, 0u);  // KITTI raw: OXTS fixes
  EXPECT_EQ(gnss, static_cast<std::int64_t>(d.gnss_published));
  EXPECT_EQ(d.latency.count(), source->size());  // every pose_t matched to its scan's publish
  for (double l : d.latency.recent()) EXPECT_GE(l, 0.0);
  const auto s = node.stats();
  EXPECT_EQ(s.scans_processed, source->size());
  EXPECT_TRUE(s.end_seen);
  EXPECT_EQ(s.end_last_seq, static_cast<std::int64_t>(source->size()) - 1);
  EXPECT_EQ(s.scans_dropped + s.scans_lost + s.decode_errors + s.invalid_messages, 0u);
  EXPECT_EQ(s.gnss_received, d.gnss_published);
  EXPECT_TRUE(node.ended());
}

// Lossless: a driver restarted while the odometry goes on (the first one died after 8 scans, without
// an end) resumes after the scans the odometry acknowledges: each seq reaches the odometry once, in
// order and bit-identical to the source, the fixes up to there go out again (kept once per utime),
// and the end holds. Without resume (--no-resume) the new driver sends everything again and the
// odometry drops the first 8 as duplicates (decision 109).
TEST(DeployNodes, LosslessDriverRestartedResumesAfterWhatTheOdometryHolds) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto source = io::openSource(drive);
  ASSERT_GT(source->size(), 10u);
  for (const bool resume : {true, false}) {
    lcm::LCM bus("memq://");
    OdometryNodeOptions oo;
    oo.lossless = true;
    oo.status_period_s = 0.2;  // its acknowledgement, repeated: what a restarted driver hears
    OdometryNode node(bus, oo);
    Handler handler(bus);
    Consumer c;
    std::thread consumer([&] { c.run(node); });
    // The first driver: 8 scans and the fixes up to them, then gone (no end).
    const auto fixes = source->gnss();
    std::size_t sent_fixes = 0;
    for (std::int64_t i = 0; i < 8; ++i) {
      const Scan scan = source->read(static_cast<std::size_t>(i));
      for (; sent_fixes < fixes.size() && fixes[sent_fixes].timestamp_s <= scan.timestamp_s; ++sent_fixes) {
        const gnss_t g = ipc::toMessage(fixes[sent_fixes], "gps");
        bus.publish(ipc::kGnssChannel, &g);
      }
      const scan_t m = ipc::toMessage(scan, i, source->sensorLabel());
      bus.publish(ipc::kScanChannel, &m);
    }
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (node.stats().acked_seq < 7 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_EQ(node.stats().acked_seq, 7);
    DriverNodeOptions dopt;
    dopt.lossless = true;
    dopt.window = 3;
    if (!resume) dopt.resume_wait_s = 0.0;
    DriverNode driver(bus, dopt);
    driver.run(*source);
    consumer.join();
    const auto d = driver.stats();
    const auto s = node.stats();
    EXPECT_TRUE(d.end_acknowledged) << driver.lastError();
    EXPECT_TRUE(node.ended());
    ASSERT_EQ(c.seqs.size(), source->size());
    for (std::size_t i = 0; i < c.seqs.size(); ++i) {
      EXPECT_EQ(c.seqs[i], static_cast<std::int64_t>(i));
      EXPECT_TRUE(samePoints(c.scans[i], source->read(i))) << "scan " << i;
    }
    EXPECT_EQ(s.scans_processed, source->size());
    EXPECT_EQ(node.gnssFixes().size(), fixes.size());
    if (resume) {
      EXPECT_EQ(d.scans_resumed, 8u);
      EXPECT_EQ(d.scans_published, source->size() - 8);
      EXPECT_EQ(s.scans_duplicate, 0u);
    } else {
      EXPECT_EQ(d.scans_resumed, 0u);
      EXPECT_EQ(d.scans_published, source->size());
      EXPECT_GE(s.scans_duplicate, 8u);
    }
  }
}

// Lossless: GNSS fixes lost on the way are sent again at the end (they are not acknowledged one by
// one): the odometry ends only with every fix the end announced, each once.
TEST(DeployNodes, LosslessEndsOnlyWithEveryFixResendingLostOnes) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto source = io::openSource(drive);
  const std::vector<GnssFix> fixes = source->gnss();
  ASSERT_GE(fixes.size(), 10u);
  lcm::LCM bus("memq://");
  OdometryNodeOptions oo;
  oo.lossless = true;
  std::set<std::int64_t> lost;  // the first send of the first, a middle and the last fix
  for (std::size_t k : {std::size_t{0}, fixes.size() / 2, fixes.size() - 1})
    lost.insert(static_cast<std::int64_t>(std::llround(fixes[k].timestamp_s * 1e6)));
  std::mutex lost_mutex;
  oo.drop_gnss = [&](std::int64_t utime) {
    std::lock_guard<std::mutex> lock(lost_mutex);
    return lost.erase(utime) > 0;
  };
  OdometryNode node(bus, oo);
  DriverNodeOptions dopt;
  dopt.lossless = true;
  dopt.window = 3;
  DriverNode driver(bus, dopt);
  Handler handler(bus);
  std::thread producer([&] { driver.run(*source); });
  Consumer c;
  c.run(node);
  producer.join();
  {
    std::lock_guard<std::mutex> lock(lost_mutex);
    EXPECT_TRUE(lost.empty()) << "a fix to lose was never sent";
  }
  EXPECT_TRUE(node.ended());
  const auto d = driver.stats();
  EXPECT_TRUE(d.end_acknowledged) << driver.lastError();
  EXPECT_GE(d.gnss_resends, 1u);
  const std::vector<GnssFix> got = node.gnssFixes();
  ASSERT_EQ(got.size(), fixes.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_NEAR(got[k].timestamp_s, fixes[k].timestamp_s, 1e-6) << "fix " << k;
    EXPECT_EQ(got[k].latitude_deg, fixes[k].latitude_deg) << "fix " << k;
  }
  EXPECT_GE(node.stats().gnss_received, fixes.size());  // the resent ones counted again
}

TEST(DeployNodes, LiveDropsSupersededScansAndCountsThem) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto source = io::openSource(drive);
  lcm::LCM bus("memq://");
  OdometryNode node(bus);  // live
  DriverNodeOptions dopt;
  dopt.rate = 4.0;  // 40 Hz: faster than the 0.06 s each scan "takes" below
  dopt.end_timeout_s = 5.0;
  DriverNode driver(bus, dopt);
  Handler handler(bus);
  std::thread producer([&] { driver.run(*source); });
  Consumer c;
  c.run(node, 0.06);
  producer.join();
  const auto s = node.stats();
  const std::uint64_t n = source->size();
  EXPECT_GT(s.scans_dropped, 0u) << "the consumer was slower than the driver";
  EXPECT_EQ(s.scans_processed + s.scans_dropped + s.scans_lost, n);
  EXPECT_EQ(s.scans_lost, 0u);  // memq loses nothing
  EXPECT_EQ(s.scans_processed, c.seqs.size());
  for (std::size_t i = 1; i < c.seqs.size(); ++i) EXPECT_GT(c.seqs[i], c.seqs[i - 1]);
  ASSERT_FALSE(c.seqs.empty());
  EXPECT_EQ(c.seqs.back(), static_cast<std::int64_t>(n) - 1);  // the newest is never dropped
  EXPECT_TRUE(driver.stats().end_acknowledged);
  const status_t st = node.status();
  bool found = false;
  for (int i = 0; i < st.num_counters; ++i) {
    if (st.counter_names[i] == "scans_dropped") {
      found = true;
      EXPECT_EQ(st.counter_values[i], static_cast<std::int64_t>(s.scans_dropped));
    }
  }
  EXPECT_TRUE(found);
  // Both statuses count what the process holds (docs/reliability.md, "Long soak").
  for (const status_t& t : {st, driver.status()}) {
    for (const char* name : {"rss_kib", "open_fds", "threads", "heap_in_use_kib"}) {
      const auto it = std::find(t.counter_names.begin(), t.counter_names.end(), name);
      ASSERT_NE(it, t.counter_names.end()) << t.process << " has no " << name;
      EXPECT_GT(t.counter_values[static_cast<std::size_t>(it - t.counter_names.begin())], 0)
          << t.process << " " << name;
    }
  }
}

TEST(DeployNodes, MalformedMessagesAreCountedLoggedOnceAndDoNotStopTheNode) {
  lcm::LCM bus("memq://");
  std::vector<std::string> warnings;
  std::mutex wm;
  OdometryNodeOptions oo;
  oo.lossless = true;
  oo.on_warning = [&](const std::string& w) {
    std::lock_guard<std::mutex> lock(wm);
    warnings.push_back(w);
  };
  OdometryNode node(bus, oo);
  Scan scan;
  scan.timestamp_s = 1.5;
  for (int i = 0; i < 100; ++i) scan.points.push_back({1.0f * i, 2.0f, 3.0f, 0.5f});
  const scan_t good = ipc::toMessage(scan, 0, "velodyne");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(good.getEncodedSize()));
  good.encode(bytes.data(), 0, static_cast<int>(bytes.size()));

  const std::uint8_t garbage[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  for (int k = 0; k < 3; ++k) {
    bus.publish(ipc::kScanChannel, garbage, sizeof(garbage));  // no message at all
    bus.publish(ipc::kScanChannel, bytes.data(), static_cast<unsigned>(bytes.size() / 2));  // truncated
    pose_t wrong{};
    wrong.frame = "world";
    wrong.child_frame = "velodyne";
    bus.publish(ipc::kScanChannel, &wrong);  // the wrong type on the channel
    scan_t bad = good;
    bad.num_coords = 3;  // sizes disagree
    bus.publish(ipc::kScanChannel, &bad);
    scan_t nan = good;
    nan.xyz[4] = NAN;
    bus.publish(ipc::kScanChannel, &nan);
    bus.publish(ipc::kScanEndChannel, garbage, sizeof(garbage));
  }
  std::vector<std::uint8_t> huge = bytes;            // a stated length far beyond the bytes
  const std::size_t at = 8 + 8 + 8 + 4 + 9 + 4 + 9;  // hash utime seq "velodyne" "velodyne" -> num_points
  huge[at] = 0x7f;
  bus.publish(ipc::kScanChannel, huge.data(), static_cast<unsigned>(huge.size()));
  bus.publish(ipc::kScanChannel, bytes.data(), static_cast<unsigned>(bytes.size()));  // then a good one
  while (bus.handleTimeout(0) > 0) {
  }
  const auto s = node.stats();
  EXPECT_EQ(s.decode_errors, 3u * 4u + 1u);  // garbage, truncated, wrong type, end garbage; huge
  EXPECT_EQ(s.invalid_messages, 3u * 2u);    // sizes, NaN
  EXPECT_EQ(warnings.size(), 3u) << "once per kind: undecodable scan, invalid scan, undecodable end";
  const auto in = node.next(1.0);
  ASSERT_TRUE(in.has_value()) << "the good scan after the bad ones";
  EXPECT_EQ(in->seq, 0);
  EXPECT_TRUE(samePoints(in->scan, scan));
  EXPECT_FALSE(node.lastError().empty());
}

}  // namespace suma::deploy

namespace suma::deploy {

TEST(DeployNodes, LiveTakesARestartedDriversStreamAndSaysWhenItWaits) {
  lcm::LCM bus("memq://");
  OdometryNodeOptions oo;
  oo.status_period_s = 0.0;
  oo.silence_warning_s = 0.1;
  OdometryNode node(bus, oo);
  Scan scan;
  scan.points = {{1, 2, 3, 4}};
  const auto send = [&](std::int64_t seq) {
    scan.timestamp_s = 0.1 * static_cast<double>(seq);
    const scan_t m = ipc::toMessage(scan, seq, "velodyne");
    bus.publish(ipc::kScanChannel, &m);
    while (bus.handleTimeout(0) > 0) {
    }
    const auto in = node.next(0.5);
    ASSERT_TRUE(in.has_value()) << "seq " << seq;
    EXPECT_EQ(in->seq, seq);
    node.done(*in, Eigen::Isometry3d::Identity(), 0);
  };
  for (std::int64_t k = 0; k < 5; ++k) send(k);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the driver is gone
  node.poll();
  EXPECT_NE(node.lastError().find("waiting for the driver"), std::string::npos) << node.lastError();
  for (std::int64_t k = 0; k < 3; ++k) send(k);  // restarted: seqs from 0 again, all taken
  const auto s = node.stats();
  EXPECT_EQ(s.stream_restarts, 1u);
  EXPECT_EQ(s.scans_processed, 8u);
  EXPECT_EQ(s.scans_lost + s.scans_dropped, 0u);
  EXPECT_NE(node.lastError().find("the driver restarted"), std::string::npos) << node.lastError();
}

}  // namespace suma::deploy

namespace suma::deploy {
namespace {

// The map stream for viewers: after a scan's pose, at most one map_points_t per period (scan time),
// at most max points, in the map frame at the scan's pose; off with 0 points.
// map_points_t reaches every viewer from the network: its two stated lengths are checked against
// the bytes before lcm-gen's decoder sizes its arrays (a 40-byte packet stating 2^31 - 1 values
// made the viewer allocate and zero 8 GB: there was no check for this type).
TEST(DeployNodes, MapPointsDecodeChecksBothLengthsFirst) {
  Scan scan;
  scan.points = {{1, 0, 0, 0}, {0, 1, 0, 0}};
  const map_points_t m = ipc::mapPointsMessage({{4, 5, 6}, {7, 8, 9}}, 3, 100, 10, &scan);
  EXPECT_EQ(m.num_values, 6);
  EXPECT_EQ(m.num_scan_values, 6);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const auto back = ipc::decode<map_points_t>(bytes.data(), bytes.size());
  ASSERT_TRUE(back);
  EXPECT_EQ(back->xyz[3], 7.0f);
  EXPECT_EQ(back->scan_xyz[4], 1.0f);
  EXPECT_FALSE(ipc::decode<map_points_t>(bytes.data(), bytes.size() - 1));   // truncated
  for (const std::size_t at : {std::size_t{28}, std::size_t{32 + 4 * 6}}) {  // num_values, num_scan_values
    std::vector<std::uint8_t> huge = bytes;                                  // LCM is big-endian: 2^31 - 1
    huge[at] = 0x7f;
    huge[at + 1] = huge[at + 2] = huge[at + 3] = 0xff;
    EXPECT_FALSE(ipc::decode<map_points_t>(huge.data(), huge.size())) << at;
    huge[at] = 0x80;  // negative
    EXPECT_FALSE(ipc::decode<map_points_t>(huge.data(), huge.size())) << at;
  }
}

TEST(DeployNodes, MapStreamIsDecimatedRateLimitedAndInTheMapFrame) {
  lcm::LCM bus("memq://");
  std::vector<map_points_t> got;
  struct Sink {
    std::vector<map_points_t>* out;
    void on(const lcm::ReceiveBuffer* b, const std::string&) {
      if (auto m = ipc::decode<map_points_t>(b->data, b->data_size)) out->push_back(*m);
    }
  } sink{&got};
  bus.subscribe(ipc::kMapPointsChannel, &Sink::on, &sink);
  OdometryNodeOptions oo;
  oo.map_stream_period_s = 0.25;
  oo.map_stream_max_points = 1000;
  OdometryNode node(bus, oo);
  IncomingScan in;
  for (int i = 0; i < 10000; ++i)
    in.scan.points.push_back({static_cast<float>(i) * 0.001f, 1.0f, 0.0f, 0.0f});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(10, 20, 30);
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int k = 0; k < 10; ++k) {  // 10 scans at 10 Hz: 0.0 .. 0.9 s -> at 0.0, 0.3, 0.6, 0.9 s
    in.seq = k;
    in.utime = 1'000'000 + k * 100'000;
    node.done(in, T, 0);
    while (bus.handleTimeout(0) > 0) {
    }
  }
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(node.stats().map_messages, 4u);
  EXPECT_EQ(got[1].scan_id, 3);
  for (const auto& m : got) {
    EXPECT_EQ(m.total_points, 10000);
    EXPECT_EQ(m.num_values % 3, 0);
    EXPECT_LE(m.num_values / 3, 1000);
    EXPECT_GE(m.num_values / 3, 900);
  }
  // point i = (0.001 i, 1, 0) rotated 90 deg about z and moved: (10 - 1, 20 + 0.001 i, 30)
  EXPECT_NEAR(got[0].xyz[0], 9.0f, 1e-4);
  EXPECT_NEAR(got[0].xyz[1], 20.0f, 1e-4);
  EXPECT_NEAR(got[0].xyz[2], 30.0f, 1e-4);
  EXPECT_NEAR(got[0].xyz[4], 20.0f + 0.01f, 1e-4);  // the second point sent is point 10
  // With a map source (suma odometry: the surfels the map gained), its points travel, decimated, as
  // they are (already in the map frame), once per due message.
  int calls = 0;
  oo.map_source = [&] {
    ++calls;
    std::vector<Eigen::Vector3f> gained;
    for (int i = 0; i < 5000; ++i) gained.emplace_back(static_cast<float>(i), -1.0f, 2.0f);
    return gained;
  };
  OdometryNode sourced(bus, oo);
  got.clear();
  for (int k = 0; k < 4; ++k) {  // 0.0 .. 0.3 s: due at 0.0 and 0.3
    in.seq = k;
    in.utime = 5'000'000 + k * 100'000;
    sourced.done(in, T, 0);
    while (bus.handleTimeout(0) > 0) {
    }
  }
  EXPECT_EQ(calls, 2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].total_points, 5000);
  EXPECT_EQ(got[0].num_values, 3 * 1000);
  EXPECT_EQ(got[0].xyz[0], 0.0f);
  EXPECT_EQ(got[0].xyz[1], -1.0f);
  EXPECT_EQ(got[0].xyz[3], 5.0f);  // every 5th
  oo.map_source = nullptr;
  oo.map_stream_max_points = 0;
  OdometryNode quiet(bus, oo);
  got.clear();
  quiet.done(in, T, 0);
  while (bus.handleTimeout(0) > 0) {
  }
  EXPECT_TRUE(got.empty());
}

}  // namespace
// The fixes the odometry forwards to the graph process (decision 104): each once, in time order, a
// late one with the next call.
TEST(DeployNodes, FixesAreTakenOnceUpToAScanTimeAndLateOnesWithTheNext) {
  lcm::LCM bus("memq://");
  OdometryNode node(bus, OdometryNodeOptions{});
  const auto publish = [&](double t) {
    GnssFix f;
    f.timestamp_s = t;
    f.latitude_deg = 49.0;
    f.longitude_deg = 8.4;
    f.quality = gnss_quality::kGps;
    const gnss_t m = ipc::toMessage(f, "gps");
    bus.publish(ipc::kGnssChannel, &m);
    while (bus.handleTimeout(0) > 0) {
    }
  };
  const auto times = [](const std::vector<GnssFix>& fixes) {  // in milliseconds (microseconds on the wire)
    std::vector<long long> t;
    for (const GnssFix& f : fixes) t.push_back(std::llround(f.timestamp_s * 1e3));
    return t;
  };
  for (const double t : {10.0, 10.1, 10.3}) publish(t);
  EXPECT_EQ(times(node.takeFixesUpTo(10.15)), (std::vector<long long>{10000, 10100}));
  EXPECT_TRUE(node.takeFixesUpTo(10.15).empty());
  publish(10.05);  // a resend of one lost live: its time has passed, it goes with the next scan
  publish(10.1);   // a repeat of one taken: not again
  EXPECT_EQ(times(node.takeFixesUpTo(10.2)), (std::vector<long long>{10050}));
  publish(10.4);
  EXPECT_EQ(times(node.takeAllFixes()), (std::vector<long long>{10300, 10400}));
  EXPECT_TRUE(node.takeAllFixes().empty());
  EXPECT_EQ(node.gnssFixes().size(), 5u);  // the georeferencing keeps them all
}

}  // namespace suma::deploy
