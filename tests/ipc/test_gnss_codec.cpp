// GnssFix -> gnss_t -> memq:// -> GnssFix keeps what georeferencing uses (quality, accuracies,
// HDOP, attitude, the antenna calibration), and a message no receiver could send is refused with
// a reason instead of reaching the georeferencing.
#include <cmath>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "suma/core/errors.hpp"
#include "suma/ipc/gnss_codec.hpp"
#include "suma/ipc/graph_codec.hpp"

namespace suma::ipc {

namespace {

struct Receiver {
  std::vector<suma::gnss_t> got;
  void on(const lcm::ReceiveBuffer*, const std::string&, const suma::gnss_t* m) { got.push_back(*m); }
};

suma::gnss_t overMemq(const suma::gnss_t& msg) {
  lcm::LCM bus("memq://");
  EXPECT_TRUE(bus.good());
  Receiver rx;
  bus.subscribe(kGnssChannel, &Receiver::on, &rx);
  EXPECT_EQ(bus.publish(kGnssChannel, &msg), 0);
  EXPECT_EQ(bus.handleTimeout(1000), 1);
  EXPECT_EQ(rx.got.size(), 1u);
  return rx.got.empty() ? suma::gnss_t{} : rx.got[0];
}

GnssFix sampleFix() {
  GnssFix f;
  f.timestamp_s = 1317034474.123456;
  f.latitude_deg = 49.030860615;
  f.longitude_deg = 8.339749312;
  f.altitude_m = 114.53;
  f.horizontal_accuracy_m = 0.12;
  f.vertical_accuracy_m = 0.3;
  f.num_satellites = 9;
  f.fix_mode = 5;
  f.quality = gnss_quality::kRtkFloat;
  f.hdop = 0.9;
  f.roll_rad = 0.01;
  f.pitch_rad = -0.02;
  return f;
}

}  // namespace

TEST(LcmGnss, FixAndCalibrationRoundTrip) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-0.81, 0.32, -0.8);
  const GnssFix in = sampleFix();
  const suma::gnss_t m = overMemq(toMessage(in, "oxts", T));
  EXPECT_EQ(m.sensor, "oxts");
  const GnssFix out = fromMessage(m);
  EXPECT_NEAR(out.timestamp_s, in.timestamp_s, 0.5e-6);  // microseconds on the wire
  EXPECT_EQ(out.latitude_deg, in.latitude_deg);
  EXPECT_EQ(out.longitude_deg, in.longitude_deg);
  EXPECT_EQ(out.altitude_m, in.altitude_m);
  EXPECT_DOUBLE_EQ(out.horizontal_accuracy_m, in.horizontal_accuracy_m);
  EXPECT_DOUBLE_EQ(out.vertical_accuracy_m, in.vertical_accuracy_m);
  EXPECT_EQ(out.num_satellites, 9);
  EXPECT_EQ(out.fix_mode, 5);
  EXPECT_EQ(out.quality, gnss_quality::kRtkFloat);
  EXPECT_EQ(out.hdop, 0.9);
  EXPECT_EQ(out.roll_rad, in.roll_rad);
  EXPECT_EQ(out.pitch_rad, in.pitch_rad);
  const auto Tout = sensorFromGnss(m);
  ASSERT_TRUE(Tout.has_value());
  EXPECT_TRUE(Tout->matrix().isApprox(T.matrix(), 1e-15));
}

TEST(LcmGnss, UnknownsStayUnknown) {
  GnssFix in;
  in.timestamp_s = 10.0;
  in.latitude_deg = -33.9;
  in.longitude_deg = 151.2;
  const suma::gnss_t m = overMemq(toMessage(in, "gps"));
  EXPECT_EQ(m.covariance_type, suma::gnss_t::COVARIANCE_UNKNOWN);
  EXPECT_EQ(m.fix_quality, suma::gnss_t::FIX_UNKNOWN);
  const GnssFix out = fromMessage(m);
  EXPECT_TRUE(std::isnan(out.horizontal_accuracy_m));
  EXPECT_TRUE(std::isnan(out.vertical_accuracy_m));
  EXPECT_TRUE(std::isnan(out.hdop));
  EXPECT_TRUE(std::isnan(out.roll_rad));
  EXPECT_EQ(out.quality, gnss_quality::kUnknown);
  EXPECT_EQ(out.num_satellites, -1);
  EXPECT_FALSE(sensorFromGnss(m).has_value());
}

TEST(LcmGnss, ImpossibleMessagesAreRefusedWithAReason) {
  auto refused = [](suma::gnss_t m, const std::string& why) {
    try {
      (void)fromMessage(m, "SUMA_GNSS");
      ADD_FAILURE() << "accepted: " << why;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("SUMA_GNSS"), std::string::npos) << e.what();
    }
  };
  const suma::gnss_t good = toMessage(sampleFix(), "gps", Eigen::Isometry3d::Identity());
  suma::gnss_t m = good;
  m.latitude_deg = 91.0;
  refused(m, "latitude / longitude out of range");
  m = good;
  m.longitude_deg = NAN;
  refused(m, "latitude / longitude out of range");
  m = good;
  m.fix_quality = 12;
  refused(m, "fix quality 12 is not on the GGA scale");
  m = good;
  m.position_covariance[8] = -1.0;
  refused(m, "the up variance is not >= 0");
  m = good;
  m.sensor_from_gnss[0] = 2.0;  // a scale, not a rotation
  refused(m, "sensor_from_gnss is not a rigid transform");
  EXPECT_NO_THROW((void)fromMessage(good));
}

}  // namespace suma::ipc
