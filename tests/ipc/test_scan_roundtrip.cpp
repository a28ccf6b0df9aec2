// A scan through real LCM (memq://, in-process and deterministic) arrives bit-identical.
#include <cstring>
#include <limits>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "suma/core/errors.hpp"
#include "suma/io/kitti_bin.hpp"
#include "suma/ipc/scan_codec.hpp"
#include "test_data.hpp"

namespace suma::ipc {

namespace {

struct Receiver {
  std::vector<suma::scan_t> got;
  void onScan(const lcm::ReceiveBuffer*, const std::string&, const suma::scan_t* msg) { got.push_back(*msg); }
};

Scan roundTrip(const Scan& in, std::int64_t seq) {
  lcm::LCM bus("memq://");
  EXPECT_TRUE(bus.good());
  Receiver rx;
  bus.subscribe(kScanChannel, &Receiver::onScan, &rx);
  const suma::scan_t msg = toMessage(in, seq, "velodyne");
  EXPECT_EQ(bus.publish(kScanChannel, &msg), 0);
  EXPECT_EQ(bus.handleTimeout(1000), 1);
  EXPECT_EQ(rx.got.size(), 1u);
  if (rx.got.empty()) return {};
  EXPECT_EQ(rx.got[0].seq, seq);
  EXPECT_EQ(rx.got[0].sensor, "velodyne");
  return fromMessage(rx.got[0]);
}

}  // namespace

TEST(LcmScan, SyntheticScanRoundTripsBitExact) {
  Scan s;
  s.timestamp_s = 1317019200.123456;
  s.points = {{1.f, 2.f, 3.f, 0.25f}, {-0.0f, 1e-30f, 7e4f, 1.0f}};
  const Scan r = roundTrip(s, 42);
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_EQ(std::memcmp(r.points.data(), s.points.data(), 32), 0);
  EXPECT_NEAR(r.timestamp_s, s.timestamp_s, 1e-6);
}

TEST(LcmScan, PerPointTimesRoundTrip) {
  Scan s;
  s.points = {{1.f, 2.f, 3.f, 0.25f}, {4.f, 5.f, 6.f, 1.0f}};
  s.time_offset_s = {0.0f, 0.05f};
  const Scan r = roundTrip(s, 3);
  EXPECT_EQ(r.time_offset_s, s.time_offset_s);
}

TEST(LcmScan, NonFinitePointIsAnInputError) {
  Scan one;
  one.points = {{1, 2, 3, 4}};
  suma::scan_t m = toMessage(one, 4, "velodyne");
  m.xyz[1] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(fromMessage(m), InputError);
}

TEST(LcmScan, EmptyScanRoundTrips) { EXPECT_TRUE(roundTrip(Scan{}, 0).points.empty()); }

TEST(LcmScan, RealKittiScanRoundTripsBitExact) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto files = io::listKittiBins(drive + "/velodyne_points/data");
  const Scan s = io::readKittiBin(files.at(5), 5);
  const Scan r = roundTrip(s, 5);
  ASSERT_EQ(r.points.size(), s.points.size());
  EXPECT_EQ(std::memcmp(r.points.data(), s.points.data(), s.points.size() * sizeof(Point)), 0);
}

TEST(LcmScan, InconsistentMessageIsAnInputError) {
  Scan one;
  one.points = {{1, 2, 3, 4}};
  suma::scan_t m = toMessage(one, 9, "velodyne");
  m.num_points = 2;  // lies about its size
  try {
    fromMessage(m);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), kScanChannel);
    EXPECT_EQ(e.frame(), 9);
  }
}

TEST(Versions, LcmIsReported) { EXPECT_EQ(lcmVersion().rfind("1.", 0), 0u) << lcmVersion(); }

}  // namespace suma::ipc
