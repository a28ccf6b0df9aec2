#include <cmath>

#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/core/sensor.hpp"

namespace suma {

TEST(SensorGeometry, KittiDefaultsAreTheReferenceParameters) {
  // docs/suma-method.md: 900 x 64, +3 .. -25 deg, depth 2 .. 75 m; the field of view raised by
  // the 0.205 deg by which the KITTI reader's elevation correction raises the beams (decision 118).
  const SensorGeometry g;
  EXPECT_EQ(g.name, "kitti_hdl64");
  EXPECT_EQ(g.width, 900);
  EXPECT_EQ(g.height, 64);
  EXPECT_DOUBLE_EQ(kKittiHdl64ElevationCorrectionDeg, 0.205);
  EXPECT_NEAR(g.fov_up_deg, 3.205, 1e-12);
  EXPECT_NEAR(g.fov_down_deg, -24.795, 1e-12);
  EXPECT_NEAR(g.fovDeg(), 28.0, 1e-12);
  EXPECT_DOUBLE_EQ(g.min_range_m, 2.0);
  EXPECT_DOUBLE_EQ(g.max_range_m, 75.0);
  const SensorGeometry p = SensorGeometry::preset("kitti_hdl64");
  EXPECT_EQ(p.width, g.width);
  EXPECT_DOUBLE_EQ(p.fov_down_deg, g.fov_down_deg);
}

TEST(SensorGeometry, EveryPresetIsValid) {
  for (const std::string& name : SensorGeometry::presetNames()) {
    const SensorGeometry g = SensorGeometry::preset(name);
    EXPECT_EQ(g.name, name);
    EXPECT_NO_THROW(g.validate()) << name;
  }
  EXPECT_EQ(SensorGeometry::presetNames().size(), 5u);
}

TEST(SensorGeometry, Vlp16RingsFallOnRowCentres) {
  // VLP-16 beams at -15, -13, ..., +15 deg must land in 16 distinct rows, at their centres.
  const SensorGeometry g = SensorGeometry::preset("vlp16");
  for (int ring = 0; ring < 16; ++ring) {
    const double elevation = 15.0 - 2.0 * ring;
    const double v = (g.fov_up_deg - elevation) / g.fovDeg() * g.height;
    EXPECT_NEAR(v, ring + 0.5, 1e-9);
  }
}

TEST(SensorGeometry, UnknownPresetNamesTheKnownOnes) {
  try {
    SensorGeometry::preset("hdl32");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("hdl32"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("vlp16"), std::string::npos);
  }
}

TEST(SensorGeometry, ValidateRejectsNonsense) {
  SensorGeometry g;
  g.fov_up_deg = -30.0;
  EXPECT_THROW(g.validate(), ConfigError);
  g = SensorGeometry{};
  g.width = 0;
  EXPECT_THROW(g.validate(), ConfigError);
  g = SensorGeometry{};
  g.max_range_m = 1.0;  // below min_range_m
  EXPECT_THROW(g.validate(), ConfigError);
}

TEST(SensorGeometry, PixelAngleIsTheLargerAxis) {
  const SensorGeometry g;  // 0.4 deg wide, 28/64 = 0.4375 deg high
  EXPECT_NEAR(g.pixelAngleRad(), 0.4375 * M_PI / 180.0, 1e-12);
}

TEST(InputError, NamesFileAndFrame) {
  const InputError e("/data/000012.bin", 12, "truncated");
  EXPECT_STREQ(e.what(), "/data/000012.bin (frame 12): truncated");
  EXPECT_EQ(e.frame(), 12);
  const InputError f("calib.txt", InputError::kNoFrame, "missing");
  EXPECT_STREQ(f.what(), "calib.txt: missing");
}

}  // namespace suma
